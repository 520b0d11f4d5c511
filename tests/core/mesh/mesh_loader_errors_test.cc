// Bad input gives a clear error and never a crash.
#include <cstdint>
#include <cstring>
#include <ostream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "core/mesh/mesh_loader.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/mesh/mesh_test_util.h"

// Failed expectations on a message print it as text, not as a list of characters.
namespace absl {
ABSL_NAMESPACE_BEGIN
inline void PrintTo(string_view s, std::ostream* os) { *os << '"' << s << '"'; }
ABSL_NAMESPACE_END
}  // namespace absl

namespace graspd {
namespace {

using ::testing::AllOf;
using ::testing::AnyOf;
using testing::ExportWithAssimp;
using ::testing::HasSubstr;
using testing::LoadOrFail;
using ::testing::Not;
using testing::ReadTestMesh;

absl::Status LoadStatus(const std::string& bytes, MeshFormat format = MeshFormat::kAuto,
                        int64_t max_faces = 5'000'000) {
  return LoadMeshFromBytes(bytes, {.format = format, .max_faces = max_faces}).status();
}

const MeshFormat kAllFormats[] = {MeshFormat::kAuto, MeshFormat::kObj, MeshFormat::kPly,
                                  MeshFormat::kStl,  MeshFormat::kOff, MeshFormat::kGltf,
                                  MeshFormat::kGlb};

TEST(MeshLoaderErrorsTest, EmptyBytes) {
  for (MeshFormat f : kAllFormats) {
    const absl::Status s = LoadStatus("", f);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << MeshFormatName(f);
    EXPECT_THAT(s.message(), HasSubstr("empty"));
  }
}

TEST(MeshLoaderErrorsTest, GarbageBytesInEveryFormat) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::string bytes(1 + rng() % 2000, '\0');
    for (char& c : bytes) c = static_cast<char>(rng());
    for (MeshFormat f : kAllFormats) {
      const absl::Status s = LoadStatus(bytes, f);
      EXPECT_FALSE(s.ok()) << MeshFormatName(f);
      EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << MeshFormatName(f) << ": " << s;
    }
  }
  const absl::Status s = LoadStatus("this is not a mesh\x01\x02\x03", MeshFormat::kAuto);
  EXPECT_THAT(s.message(), AllOf(HasSubstr("could not read the mesh"),
                                 HasSubstr("none of the formats graspd reads")));
  const absl::Status p = LoadStatus("this is not a mesh\x01\x02", MeshFormat::kPly);
  EXPECT_THAT(p.message(),
              AllOf(HasSubstr("format \"ply\""), HasSubstr("a PLY file starts with a line `ply`")));
}

TEST(MeshLoaderErrorsTest, TruncatedFilesFailCleanly) {
  const std::string cube = ReadTestMesh("cube.obj");
  const TriangleMesh mesh = LoadOrFail(cube, {.format = MeshFormat::kObj}).mesh;
  const std::string inputs[] = {ExportWithAssimp(cube, "stlb"), ExportWithAssimp(cube, "plyb"),
                                testing::WriteBinaryPly(mesh),  ExportWithAssimp(cube, "glb2"),
                                ExportWithAssimp(cube, "stl"),  testing::WriteOff(mesh)};
  for (const std::string& full : inputs) {
    ASSERT_FALSE(full.empty());
    for (size_t len : {full.size() - 1, full.size() - 7, full.size() / 2, full.size() / 3,
                       size_t{90}, size_t{84}, size_t{40}, size_t{5}}) {
      const std::string cut = full.substr(0, len);
      for (MeshFormat f : kAllFormats) {
        const auto loaded = LoadMeshFromBytes(cut, {.format = f});
        // Cutting text at a line end can leave a valid smaller mesh; whatever loads must be sane.
        if (loaded.ok()) {
          EXPECT_LE(loaded->mesh.num_faces(), 12);
          for (const auto& face : loaded->mesh.faces) {
            for (int32_t v : face) {
              EXPECT_GE(v, 0);
              EXPECT_LT(v, loaded->mesh.num_vertices());
            }
          }
        } else {
          EXPECT_EQ(loaded.status().code(), absl::StatusCode::kInvalidArgument) << loaded.status();
        }
      }
    }
  }
  // A binary STL cut short is never read.
  const std::string stlb = ExportWithAssimp(cube, "stlb");
  const absl::Status s = LoadStatus(stlb.substr(0, stlb.size() - 10), MeshFormat::kStl);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("format \"stl\""));
}

TEST(MeshLoaderErrorsTest, BinaryStlWhoseCountLies) {
  std::string stlb = ExportWithAssimp(ReadTestMesh("cube.obj"), "stlb");
  ASSERT_GE(stlb.size(), 84u);
  for (uint32_t count : {13u, 11u, 1000000u, 0xFFFFFFFFu, 0u}) {
    std::string bytes = stlb;
    std::memcpy(bytes.data() + 80, &count, 4);
    for (MeshFormat f : {MeshFormat::kStl, MeshFormat::kAuto}) {
      const absl::Status s = LoadStatus(bytes, f);
      EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << count << " " << s;
    }
    // Issue 15: the message gives the count, the size it implies and the file's size.
    EXPECT_THAT(LoadStatus(bytes, MeshFormat::kStl).message(),
                AllOf(HasSubstr(absl::StrCat("binary STL byte offset 80: the triangle count ",
                                             count, " needs 84 + 50 x ", count, " = ",
                                             84 + 50 * uint64_t{count}, " bytes")),
                      HasSubstr(absl::StrCat("but the file has ", bytes.size())),
                      HasSubstr("truncated or its count is wrong")));
    // Without a format the bytes are none of the six (a binary STL has no magic number), and
    // the message says what they would be as a binary STL.
    EXPECT_THAT(LoadStatus(bytes, MeshFormat::kAuto).message(),
                AllOf(HasSubstr("none of the formats graspd reads"),
                      HasSubstr(absl::StrCat("If it is a binary STL, it is truncated or its "
                                             "triangle count is wrong: the count at byte 80 is ",
                                             count, ", which needs 84 + 50 x ", count, " = ",
                                             84 + 50 * uint64_t{count}, " bytes, and the file has ",
                                             bytes.size()))));
  }
  // Text that is no format gets no such guess.
  EXPECT_THAT(LoadStatus(std::string(200, 'x'), MeshFormat::kAuto).message(),
              Not(HasSubstr("binary STL")));
}

// Issue 15: editors on Windows start a text file with a UTF-8 byte-order mark; assimp read it
// as part of the first statement ("vertex index out of range").
TEST(MeshLoaderErrorsTest, AnObjWithAByteOrderMarkLoads) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const LoadedMesh plain = LoadOrFail(tri, {.format = MeshFormat::kObj});
  for (MeshFormat f : {MeshFormat::kObj, MeshFormat::kAuto}) {
    const LoadedMesh bom = LoadOrFail("\xEF\xBB\xBF" + tri, {.format = f});
    EXPECT_EQ(bom.mesh.vertices, plain.mesh.vertices) << MeshFormatName(f);
    EXPECT_EQ(bom.mesh.faces, plain.mesh.faces) << MeshFormatName(f);
  }
}

TEST(MeshLoaderErrorsTest, BinaryPlyWhoseCountsLie) {
  const TriangleMesh cube = LoadOrFail(ReadTestMesh("cube.obj"), {.format = MeshFormat::kObj}).mesh;
  const std::string good = testing::WriteBinaryPly(cube);
  struct Lie {
    const char* from;
    const char* to;
  };
  // One vertex too many shifts the face data by 12 bytes; assimp then reads garbage faces,
  // which must either be refused or at least be valid indices.
  {
    std::string bytes = good;
    bytes.replace(bytes.find("element vertex 8"), 16, "element vertex 9");
    const auto loaded = LoadMeshFromBytes(bytes, {.format = MeshFormat::kPly});
    if (loaded.ok()) {
      for (const auto& face : loaded->mesh.faces) {
        for (int32_t v : face) EXPECT_LT(v, loaded->mesh.num_vertices());
      }
    }
  }
  for (const Lie& lie : {Lie{"element vertex 8", "element vertex 2000000000"},
                         Lie{"element face 12", "element face 13"},
                         Lie{"element face 12", "element face 2000000000"},
                         Lie{"element vertex 8", "element vertex 4"}}) {
    std::string bytes = good;
    const size_t pos = bytes.find(lie.from);
    ASSERT_NE(pos, std::string::npos);
    bytes.replace(pos, std::strlen(lie.from), lie.to);
    for (MeshFormat f : {MeshFormat::kPly, MeshFormat::kAuto}) {
      const auto loaded = LoadMeshFromBytes(bytes, {.format = f});
      EXPECT_FALSE(loaded.ok()) << lie.to << " loaded "
                                << (loaded.ok() ? loaded->mesh.num_faces() : 0);
      if (!loaded.ok()) {
        EXPECT_TRUE(loaded.status().code() == absl::StatusCode::kInvalidArgument ||
                    loaded.status().code() == absl::StatusCode::kResourceExhausted)
            << loaded.status();
      }
    }
  }
  const absl::Status big =
      LoadStatus(good.substr(0, good.find("element vertex 8")) + "element vertex 2000000000" +
                     good.substr(good.find("element vertex 8") + 16),
                 MeshFormat::kPly);
  EXPECT_THAT(big.message(), AllOf(HasSubstr("PLY header: the element counts need at least"),
                                   HasSubstr("the counts are wrong or the file is truncated")));
  // Face indices beyond the vertices.
  TriangleMesh bad = cube;
  bad.faces[3][1] = 100;
  const absl::Status s = LoadStatus(testing::WriteBinaryPly(bad), MeshFormat::kPly);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
}

// A binary PLY triangle whose face list length is `length` (as `length_type`), the bytes
// after it unchanged.
std::string BinaryPlyTriangle(const std::string& length_type, uint64_t length,
                              const std::string& face_count = "1") {
  std::string ply = absl::StrCat(
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face ",
      face_count, "\nproperty list ", length_type, " int vertex_indices\nend_header\n");
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  ply.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  const int size = length_type == "uchar" || length_type == "char" ? 1 : 4;
  for (int b = 0; b < size; ++b) ply.push_back(static_cast<char>((length >> (8 * b)) & 0xff));
  const int32_t corners[3] = {0, 1, 2};
  ply.append(reinterpret_cast<const char*>(corners), sizeof(corners));
  return ply;
}

// tests/fuzz/mesh_upload_fuzzer: assimp reads the leading digits of an element count
// ("200000000images0" is 2e8 faces, 3.2 GB) and allocates a list from the length it reads,
// however few bytes are left (a face of 0x7fffffff corners, 32 GB). Both are refused first.
TEST(MeshLoaderErrorsTest, Issue6PlyCountsAndListLengthsMatchTheBytes) {
  ASSERT_TRUE(LoadStatus(BinaryPlyTriangle("uchar", 3), MeshFormat::kPly).ok());
  ASSERT_TRUE(LoadStatus(BinaryPlyTriangle("uint", 3), MeshFormat::kAuto).ok());
  for (const char* count : {"200000000images0", "1e9", "-3", "0x10"}) {
    const absl::Status s = LoadStatus(BinaryPlyTriangle("uchar", 3, count), MeshFormat::kPly);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << count;
    EXPECT_THAT(s.message(), AllOf(HasSubstr("PLY header line 7"), HasSubstr("element `face`"),
                                   HasSubstr(count), HasSubstr("non-negative decimal integer")));
  }
  // The CI fuzz run: assimp takes the magic in any case, and "plY" skipped our checks (an ASCII
  // value that is not a number then leaked inside assimp). The checks run for any PLY now.
  std::string ascii = absl::StrCat(
      "plY\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n",
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_TRUE(LoadStatus(ascii, MeshFormat::kPly).ok()) << LoadStatus(ascii, MeshFormat::kPly);
  EXPECT_TRUE(LoadStatus(ascii, MeshFormat::kAuto).ok());
  ascii.replace(ascii.find("1 0 0\n"), 6, "1 0 0\x01v 1 0 0\n");
  EXPECT_THAT(LoadStatus(ascii, MeshFormat::kPly).message(),
              HasSubstr("PLY line 11 (vertex 1): `0\\x01v` (property `z`) is not a number"));
  // tests/fuzz/mesh_upload_fuzzer: end_header glued to the last property line made assimp read
  // the binary data as header (SEGV).
  std::string glued = BinaryPlyTriangle("uchar", 3);
  glued.replace(glued.find("indices\nend_header"), 8, "indices*");
  EXPECT_THAT(LoadStatus(glued, MeshFormat::kPly).message(),
              HasSubstr("end_header does not start a line of its own"));
  for (uint64_t length : {uint64_t{0x7fffffff}, uint64_t{0xffffffff}, uint64_t{4}}) {
    const absl::Status s = LoadStatus(BinaryPlyTriangle("uint", length), MeshFormat::kPly);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << length;
    EXPECT_THAT(s.message(), AllOf(HasSubstr("PLY byte offset 204 (face 0)"),
                                   HasSubstr(absl::StrCat("a list of ", length, " values")),
                                   HasSubstr("does not fit in the 12 bytes left")));
  }
  const absl::Status negative = LoadStatus(BinaryPlyTriangle("int", 0xffffffff), MeshFormat::kPly);
  EXPECT_THAT(negative.message(), HasSubstr("negative length")) << negative;
  std::string float_length = BinaryPlyTriangle("uint", 3);
  float_length.replace(float_length.find("list uint"), 9, "list float");
  EXPECT_THAT(LoadStatus(float_length, MeshFormat::kPly).message(),
              HasSubstr("list length type of `vertex_indices` is `float`; a list length must be "
                        "an integer"));
}

TEST(MeshLoaderErrorsTest, OffWhoseCountsLie) {
  for (const char* off : {"OFF\n2000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                          "OFF\n3 2000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                          "OFF 3 900000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"}) {
    for (MeshFormat f : {MeshFormat::kOff, MeshFormat::kAuto}) {
      const absl::Status s = LoadStatus(off, f);
      EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << off;
      EXPECT_THAT(s.message(), AllOf(HasSubstr("faces need at least"),
                                     HasSubstr("the counts are wrong or the file is truncated")));
    }
  }
  EXPECT_TRUE(LoadStatus("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", MeshFormat::kOff).ok());
}

// tests/fuzz/mesh_upload_fuzzer: with a glTF hint, assimp sniffed the bytes with all its other
// importers once both glTF importers refused them, and the OFF reader allocated 32 GB for the
// declared face count. Only the given format's importers may read an upload.
TEST(MeshLoaderErrorsTest, Issue6OnlyTheGivenFormatsImportersReadTheBytes) {
  const std::string off = "OFF\n3 2000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  for (MeshFormat f : {MeshFormat::kGlb, MeshFormat::kStl, MeshFormat::kPly}) {
    const absl::Status s = LoadStatus(off, f);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << MeshFormatName(f) << ": " << s;
    EXPECT_THAT(s.message(),
                HasSubstr(absl::StrCat("as format \"", MeshFormatName(f), "\" (as given)")));
  }
  // glTF is JSON, which the loader parses itself first (tests/core/mesh/gltf_checks_test.cc).
  EXPECT_THAT(LoadStatus(off, MeshFormat::kGltf).message(), HasSubstr("is not valid JSON"));
  // Detected as OFF (any case), so the OFF checks run.
  for (const char* keyword : {"OFF", "off", "COFF"}) {
    const absl::Status s = LoadStatus(absl::StrCat(keyword, off.substr(3)), MeshFormat::kAuto);
    EXPECT_THAT(s.message(), AllOf(HasSubstr("OFF line 2: 3 vertices and 2000000000 faces"),
                                   HasSubstr("the counts are wrong or the file is truncated")))
        << s;
  }
}

// Without a format, the loader picks one of the six formats graspd reads from the bytes; the
// other formats assimp knows are refused, not parsed (their readers are not guarded).
TEST(MeshLoaderErrorsTest, Issue6DetectionKnowsOnlyOurFormats) {
  const std::string directx =
      "xof 0303txt 0032\nMesh {\n 3;\n 0.0;0.0;0.0;,\n 1.0;0.0;0.0;,\n 0.0;1.0;0.0;;\n 1;\n"
      " 3;0,1,2;;\n}\n";
  const absl::Status s = LoadStatus(directx, MeshFormat::kAuto);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  EXPECT_THAT(s.message(), AllOf(HasSubstr("none of the formats graspd reads"),
                                 HasSubstr("xof 0303txt"), HasSubstr("give its format")));
  // OBJ has no magic number: a statement at the start of a line is enough.
  // Indented statements too (assimp alone would skip an indented `v`).
  EXPECT_TRUE(LoadStatus("# a triangle\n\n  v 0 0 0\nv 1 0 0\n\tv 0 1 0\n f 1 2 3\n").ok());
  EXPECT_TRUE(LoadStatus("o tri\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").ok());
}

// tests/fuzz/mesh_upload_fuzzer: assimp's OBJ parser picks a statement by its first letter, and
// "ou 0" (an object, to it) after a one-corner face made it leak its mesh (LeakSanitizer; the
// asan preset runs this test under it). Only v, vt, vn and f lines reach assimp now.
TEST(MeshLoaderErrorsTest, Issue6ObjStatementsOtherThanGeometryNeverReachAssimp) {
  const absl::Status s = LoadStatus("v 0 0 0\nf 1\nou 0\nv", MeshFormat::kObj);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  // Unknown and ignored statements change nothing about the mesh.
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const LoadedMesh plain = LoadOrFail(tri, {.format = MeshFormat::kObj});
  const LoadedMesh noisy = LoadOrFail(absl::StrCat("ou 0\ngx y\nmtllib a.mtl\nusemtl m\n", tri,
                                                   "vp 0.5\nl 1 2\np 3\ncstype bezier\n"),
                                      {.format = MeshFormat::kObj});
  EXPECT_EQ(noisy.mesh.vertices, plain.mesh.vertices);
  EXPECT_EQ(noisy.mesh.faces, plain.mesh.faces);
  // assimp also ends a line at NUL ("o 4" after it leaked the same way): geometry lines must
  // be plain text; \r\n, lone \r and backslash continuations are lines as the OBJ spec says.
  const std::string nul("v 0 0 0\nv\nf 1\0o 4", 16);
  const absl::Status s2 = LoadStatus(nul, MeshFormat::kAuto);
  EXPECT_THAT(s2.message(), HasSubstr("OBJ line 2: a `v` statement needs 3 coordinates, found 0"))
      << s2;
  EXPECT_THAT(LoadStatus("v 0 0 0\nv 1 0 0\fo 1\nv 0 1 0\nf 1 2 3\n").message(),
              HasSubstr("OBJ line 2: `o` after the coordinates of a `v` statement is not a "
                        "number"));
  for (const char* variant :
       {"v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n", "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r",
        "v 0 0 0\nv 1 \\\n0 0\nv 0 1 0\nf 1 \\\r\n 2 3\n"}) {
    const LoadedMesh m = LoadOrFail(variant, {.format = MeshFormat::kObj});
    EXPECT_EQ(m.mesh.vertices, plain.mesh.vertices) << variant;
    EXPECT_EQ(m.mesh.faces, plain.mesh.faces) << variant;
  }
}

TEST(MeshLoaderErrorsTest, NonFiniteCoordinatesNameTheVertex) {
  const std::string tail = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 2 3 4\n";
  for (const char* bad : {"nan", "inf", "-inf", "NaN"}) {
    const std::string obj = tail.substr(0, 24) + "v 0 " + bad + " 1\n" + tail.substr(24);
    const absl::Status s = LoadStatus(obj, MeshFormat::kObj);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_THAT(s.message(), AllOf(HasSubstr("OBJ line 4: vertex coordinate"),
                                   HasSubstr(absl::StrCat("`", bad, "` is non-finite"))))
        << s;
  }
  const std::string off = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 inf 1\n3 0 1 2\n3 1 2 3\n";
  const absl::Status s = LoadStatus(off, MeshFormat::kOff);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  if (!s.ok()) {
    EXPECT_THAT(s.message(), AnyOf(HasSubstr("non-finite"), HasSubstr("assimp")));
  }
}

TEST(MeshLoaderErrorsTest, NoTriangles) {
  for (const char* obj :
       {"v 0 0 0\nv 1 0 0\nv 0 1 0\n", "v 0 0 0\nv 1 0 0\nl 1 2\n", "# only a comment\n"}) {
    const absl::Status s = LoadStatus(obj, MeshFormat::kObj);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << obj;
    EXPECT_THAT(s.message(), AnyOf(HasSubstr("no triangles"), HasSubstr("could not read"))) << s;
  }
  const absl::Status s = LoadStatus("v 0 0 0\nv 1 0 0\nv 0 1 0\n", MeshFormat::kObj);
  EXPECT_THAT(s.message(), HasSubstr("the file has no triangles"));
  const absl::Status ply = LoadStatus(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
      MeshFormat::kPly);
  EXPECT_EQ(ply.code(), absl::StatusCode::kInvalidArgument) << ply;
}

TEST(MeshLoaderErrorsTest, AnAsciiPlyCutShortIsRefusedNotZeroFilled) {
  // assimp would load every declared vertex and face, the missing ones as zeros.
  const std::string whole = testing::WriteAsciiPly(
      LoadOrFail(ReadTestMesh("cube.obj"), {.format = MeshFormat::kObj}).mesh);
  ASSERT_TRUE(LoadStatus(whole, MeshFormat::kPly).ok());
  for (double fraction : {0.5, 0.8, 0.97}) {
    const std::string cut = whole.substr(0, static_cast<size_t>(fraction * whole.size()));
    const absl::Status s = LoadStatus(cut, MeshFormat::kPly);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << fraction;
    // Each cut names where the data ends short (the header's counts, a record's line).
    EXPECT_THAT(s.message(), AllOf(HasSubstr("PLY "), HasSubstr("truncated")))
        << fraction << ": " << s;
    // Past the byte-count check, only the record check can tell, naming the record's line.
    if (fraction > 0.9) {
      EXPECT_THAT(s.message(), HasSubstr("PLY line ")) << s;
    }
  }
  // A record with a value too many is as malformed as one with a value too few.
  const std::string extra = absl::StrReplaceAll(whole, {{"end_header\n", "end_header\n9 "}});
  EXPECT_THAT(LoadStatus(extra, MeshFormat::kPly).message(),
              HasSubstr("PLY line 10 (vertex 0): more values than the 3 properties of `vertex`"));
}

TEST(MeshLoaderErrorsTest, AllFacesDegenerate) {
  const absl::Status s = LoadStatus(
      "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\nf 1 1 2\n", MeshFormat::kObj);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), AllOf(HasSubstr("all 3 faces are degenerate"), HasSubstr("zero area")));
}

// Three pages of a book on one spine: the spine has three faces, the other six edges one each.
// A degenerate face (a repeated vertex) has no edges to count.
TEST(MeshLoaderErrorsTest, TheReportCountsBoundaryAndNonManifoldEdges) {
  const LoadedMesh m = LoadOrFail(
      "v 0 0 0\nv 0 0 1\nv 1 0 0\nv 0 1 0\nv -1 -1 0\nf 1 2 3\nf 2 1 4\nf 1 2 5\nf 1 1 3\n",
      {.format = MeshFormat::kObj});
  EXPECT_EQ(m.report.non_manifold_edges, 1);
  EXPECT_EQ(m.report.boundary_edges, 6);
  EXPECT_FALSE(m.report.closed());
}

TEST(MeshLoaderErrorsTest, ASingleFaceIsValidButOpen) {
  const LoadedMesh m =
      LoadOrFail("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", {.format = MeshFormat::kObj});
  ASSERT_EQ(m.mesh.num_faces(), 1);
  EXPECT_EQ(m.mesh.faces[0], (std::array<int32_t, 3>{0, 1, 2}));
  EXPECT_EQ(m.report.boundary_edges, 3);
  EXPECT_FALSE(m.report.closed());
  EXPECT_FALSE(m.report.flipped_inside_out);
  EXPECT_EQ(m.report.reoriented_faces, 0);
}

TEST(MeshLoaderErrorsTest, TooManyFaces) {
  const std::string cube = ReadTestMesh("cube.obj");
  const absl::Status s = LoadStatus(cube, MeshFormat::kObj, 11);
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(s.message(), AllOf(HasSubstr("12 triangles"), HasSubstr("limit of 11")));
  EXPECT_TRUE(LoadStatus(cube, MeshFormat::kObj, 12).ok());
  // A pentagon counts as three triangles.
  const std::string pentagon = "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n";
  EXPECT_EQ(LoadStatus(pentagon, MeshFormat::kObj, 2).code(), absl::StatusCode::kResourceExhausted);
  EXPECT_TRUE(LoadStatus(pentagon, MeshFormat::kObj, 3).ok());
}

// `glb` (version 2) with its JSON chunk replaced by `json`; the chunks after it unchanged.
std::string WithGlbJson(const std::string& glb, std::string json) {
  const auto u32_at = [&](size_t at) {
    uint32_t v = 0;
    for (int b = 3; b >= 0; --b) v = (v << 8) | static_cast<unsigned char>(glb[at + b]);
    return v;
  };
  const auto u32 = [](size_t v) {
    std::string out(4, '\0');
    for (int b = 0; b < 4; ++b) out[b] = static_cast<char>((v >> (8 * b)) & 0xff);
    return out;
  };
  const std::string rest = glb.substr(20 + u32_at(12));
  json.resize((json.size() + 3) / 4 * 4, ' ');
  return absl::StrCat(glb.substr(0, 8), u32(20 + json.size() + rest.size()), u32(json.size()),
                      "JSON", json, rest);
}

// Probing assimp 5.2's glTF readers beyond the fuzzer's 16 KiB inputs: 300,000 nested objects
// overflowed the stack (a server crash from a 2 MB upload), and a sparse accessor whose count
// exceeds its data overflowed a heap buffer (ASan). Both are refused before assimp.
TEST(MeshLoaderErrorsTest, Issue6GltfNestingAndSparseAccessorsAreRefusedBeforeAssimp) {
  const std::string cube = ReadTestMesh("cube.obj");
  const std::string glb = ExportWithAssimp(cube, "glb2");
  const std::string glb_json = glb.substr(20, glb.find("BIN", 20) - 24);
  ASSERT_EQ(glb_json.front(), '{');
  for (const bool binary : {false, true}) {
    const std::string json = binary ? glb_json : ExportWithAssimp(cube, "gltf2");
    const size_t accessor = json.find("\"componentType\"");
    ASSERT_NE(accessor, std::string::npos);
    // The file with `member` added to its first accessor.
    const auto with = [&](absl::string_view member) {
      std::string out = json;
      out.insert(accessor, absl::StrCat(member, ","));
      return binary ? WithGlbJson(glb, out) : out;
    };
    const std::string sparse = with(
        "\"sparse\" : {\"count\": 2000000000, \"indices\": {\"bufferView\": 0, \"componentType\": "
        "5123}, \"values\": {\"bufferView\": 0}}");
    std::string deep;
    for (int i = 0; i < 300000; ++i) deep += "{\"a\":";
    deep += "1" + std::string(300000, '}');
    for (MeshFormat f : {MeshFormat::kGltf, MeshFormat::kGlb, MeshFormat::kAuto}) {
      const std::string name = absl::StrCat(binary ? "glb" : "gltf", " as ", MeshFormatName(f));
      EXPECT_TRUE(LoadStatus(with("\"name\": \"x\""), f).ok()) << name;
      // "sparse" as a value, and moderate nesting, are fine.
      EXPECT_TRUE(LoadStatus(with("\"name\": \"sparse\""), f).ok()) << name;
      const absl::Status nested =
          LoadStatus(with("\"extras\": {\"a\": {\"b\": {\"c\": [[1]]}}}"), f);
      EXPECT_TRUE(nested.ok()) << name << ": " << nested;
      const absl::Status s = LoadStatus(sparse, f);
      EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << name;
      EXPECT_THAT(s.message(), HasSubstr("sparse accessor")) << name;
      const absl::Status d = LoadStatus(with(absl::StrCat("\"extras\": ", deep)), f);
      EXPECT_EQ(d.code(), absl::StatusCode::kInvalidArgument) << name;
      EXPECT_THAT(d.message(), HasSubstr("nests objects and arrays more than 64 deep")) << name;
    }
  }
}

TEST(MeshLoaderErrorsTest, ExternalFilesAreNeverOpened) {
  // An OBJ naming a material library and a glTF naming an external buffer: neither is read from
  // disk. The OBJ still loads (materials do not matter), the glTF fails with assimp's message.
  const LoadedMesh m = LoadOrFail("mtllib /etc/passwd\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
                                  {.format = MeshFormat::kObj});
  EXPECT_EQ(m.mesh.num_faces(), 1);
  std::string gltf = ExportWithAssimp(ReadTestMesh("cube.obj"), "gltf2");
  const size_t pos = gltf.find("data:application/octet-stream;base64,");
  ASSERT_NE(pos, std::string::npos);
  const size_t end = gltf.find('"', pos);
  gltf.replace(pos, end - pos, "/etc/hostname");
  const absl::Status s = LoadStatus(gltf, MeshFormat::kGltf);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
}

}  // namespace
}  // namespace graspd

namespace graspd {
namespace {

// assimp 5.2 leaks when an ASCII STL ends inside a facet (LeakSanitizer in the asan preset
// caught it through TruncatedFilesFailCleanly); the loader now refuses such files first.
TEST(MeshLoaderErrorsTest, Issue2AsciiStlCutInsideAFacetIsRefusedBeforeAssimp) {
  const std::string stl =
      "solid cut\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n";
  const auto loaded = LoadMeshFromBytes(stl, {.format = MeshFormat::kStl});
  EXPECT_EQ(loaded.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(loaded.status().message()), ::testing::HasSubstr("incomplete"));
  const std::string whole = stl + "   vertex 0 1 0\n  endloop\n endfacet\nendsolid cut\n";
  const auto ok = LoadMeshFromBytes(whole, {.format = MeshFormat::kStl});
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(ok->mesh.num_faces(), 1);
}

// Issue 6 (tests/fuzz/mesh_upload_fuzzer): assimp 5.2 also leaks on ASCII STL that is closed
// (as many endfacet as facet, endsolid last) but that it gives up on inside: a coordinate it
// cannot parse, a facet with two vertices. The loader walks the text as assimp does first.
TEST(MeshLoaderErrorsTest, Issue6AsciiStlAssimpWouldGiveUpOnIsRefusedBeforeAssimp) {
  const std::string head = "solid s\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n";
  const std::string tail = "  endloop\n endfacet\nendsolid s\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {head + "   vertex 1 0 0\n   vertex 0 1 banana\n" + tail, "not three numbers"},
      {head + "   vertex 1 0 0\n" + tail, "fewer than 3 vertices"},
      {head + "   vertex 1 0 0\n   vertex 0 1 0e\n" + tail, "not three numbers"},
      {"solid s\n facet normal 0 0 x\n" + tail, "not three numbers"},
      {"solid s\nendsolid s\n", "the file has no triangles"},
  };
  for (const auto& [stl, message] : cases) {
    const absl::Status s = LoadStatus(stl, MeshFormat::kStl);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << stl;
    EXPECT_THAT(std::string(s.message()), ::testing::HasSubstr(message)) << stl;
  }
  // A solid name of 1024 characters or more made assimp leak; the STL reader takes any name.
  const std::string long_name = "solid " + std::string(1100, 'n') + "\n" + head.substr(8) +
                                "   vertex 1 0 0\n" + "   vertex 0 1 0\n" + tail;
  const auto named = LoadMeshFromBytes(long_name, {.format = MeshFormat::kStl});
  ASSERT_TRUE(named.ok()) << named.status();
  EXPECT_EQ(named->mesh.num_faces(), 1);
  // Exponents, signs and "+" still load, and a 4th vertex too.
  const std::string ok =
      head + "   vertex 1e0 -0 +0\n   vertex .0 1.5E+0 0.\n" + "   vertex 9 9 9\n" + tail;
  EXPECT_TRUE(LoadStatus(ok, MeshFormat::kStl).ok()) << LoadStatus(ok, MeshFormat::kStl);
}

// Issue 6 (tests/fuzz/mesh_upload_fuzzer): assimp 5.2 throws on an ASCII PLY value it cannot
// read as a number and leaks the mesh it was filling.
TEST(MeshLoaderErrorsTest, Issue6AsciiPlyValueThatIsNotANumberIsRefusedBeforeAssimp) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const absl::Status s = LoadStatus(head + "0 0 0\n1 0 0\n0 q 0\n3 0 1 2\n", MeshFormat::kPly);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()),
              ::testing::HasSubstr("PLY line 12 (vertex 2): `q` (property `y`) is not a number"));
  EXPECT_TRUE(LoadStatus(head + "0 0 0\n1e0 +0 -0\n.0 1. 0\n3 0 1 2\n", MeshFormat::kPly).ok());
}

// Issue 6 (tests/fuzz/mesh_upload_fuzzer): a closed mesh with a vertex no face uses made CGAL's
// orient_to_bound_a_volume read out of bounds (the isolated vertex has no halfedge).
TEST(MeshLoaderErrorsTest, Issue6ClosedMeshWithAnUnusedVertexLoadsOriented) {
  const std::string octahedron =
      "v 5 5 5\nv 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n"
      "f 2 4 6\nf 4 3 6\nf 3 5 6\nf 5 2 6\nf 4 2 7\nf 3 4 7\nf 5 3 7\nf 2 5 7\n";
  const auto loaded = LoadMeshFromBytes(octahedron, {.format = MeshFormat::kObj});
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->report.unused_vertices, 1);
  EXPECT_TRUE(loaded->report.closed());
  EXPECT_FALSE(loaded->report.flipped_inside_out);
  EXPECT_EQ(loaded->report.reoriented_faces, 0);
}

// Issue 6: assimp's OFF reader silently replaces an out-of-range index by the last vertex.
TEST(MeshLoaderErrorsTest, Issue6OffIndexOutOfRangeIsRefused) {
  const absl::Status s =
      LoadStatus("OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 1 2 9\n", MeshFormat::kOff);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()),
              ::testing::HasSubstr("OFF line 8: face 1 refers to vertex 9, but there are 4 "
                                   "vertices (0-based indices)"));
}

// Issue 6: coordinates of 1e300 used to be reported as "all faces are degenerate".
TEST(MeshLoaderErrorsTest, Issue6HugeCoordinatesAskForRescaling) {
  const absl::Status s =
      LoadStatus("v 0 0 0\nv 1e300 0 0\nv 0 1e300 0\nf 1 2 3\n", MeshFormat::kObj);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), ::testing::HasSubstr("rescale the mesh"));
  EXPECT_TRUE(LoadStatus("v 0 0 0\nv 1e9 0 0\nv 0 1e9 0\nf 1 2 3\n", MeshFormat::kObj).ok());
}

}  // namespace
}  // namespace graspd
