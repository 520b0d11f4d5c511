// gzip uploads (issue 15, item 4): decompressed transparently whatever the format, with a limit
// on the decompressed size; corrupt or truncated gzip is a clear error.
#include <string>

#include "absl/strings/str_cat.h"
#include "core/mesh/mesh_loader.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/mesh/mesh_test_util.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using ::testing::AllOf;
using testing::Gzip;
using ::testing::HasSubstr;
using testing::LoadOrFail;
using testing::ReadTestMesh;

void ExpectSameMesh(const LoadedMesh& a, const LoadedMesh& b, const std::string& what) {
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices) << what;
  EXPECT_EQ(a.mesh.faces, b.mesh.faces) << what;
  EXPECT_EQ(a.report.reoriented_faces, b.report.reoriented_faces) << what;
}

TEST(MeshLoaderGzipTest, CompressedFilesLoadAsThePlainOnesInEveryFormat) {
  const std::string obj = ReadTestMesh("cube.obj");
  const LoadedMesh plain = LoadOrFail(obj, {.format = MeshFormat::kObj});
  const std::string inputs[][2] = {{"obj", obj},
                                   {"ply", testing::WriteBinaryPly(plain.mesh)},
                                   {"ply", testing::WriteAsciiPly(plain.mesh)},
                                   {"off", testing::WriteOff(plain.mesh)}};
  for (const auto& [name, bytes] : inputs) {
    const LoadedMesh expected = LoadOrFail(bytes, {});
    const std::string gz = Gzip(bytes);
    ASSERT_EQ(gz.substr(0, 2), "\x1f\x8b");
    ExpectSameMesh(LoadOrFail(gz, {}), expected, name + " detected");
    ExpectSameMesh(LoadOrFail(gz, {.format = *ParseMeshFormat(name)}), expected, name + " given");
  }
  // Two members concatenated are one file, as gunzip reads them.
  const size_t half = obj.find("f ");
  ExpectSameMesh(LoadOrFail(Gzip(obj.substr(0, half)) + Gzip(obj.substr(half)), {}), plain,
                 "two members");
}

TEST(MeshLoaderGzipTest, MoreDecompressedBytesThanTheLimitAreRefused) {
  const std::string obj = ReadTestMesh("cube.obj");
  const std::string gz = Gzip(obj);
  EXPECT_TRUE(
      LoadMeshFromBytes(gz, {.max_decompressed_bytes = static_cast<int64_t>(obj.size())}).ok());
  const absl::Status s =
      LoadMeshFromBytes(gz, {.max_decompressed_bytes = static_cast<int64_t>(obj.size()) - 1})
          .status();
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted) << s;
  EXPECT_THAT(s.message(), HasSubstr(absl::StrCat("decompresses to more than the limit of ",
                                                  obj.size() - 1, " bytes")));
  // A zip bomb: 64 MiB of one OBJ line in about 64 KiB, against a 1 MiB limit.
  std::string lines;
  for (int i = 0; i < (1 << 23); ++i) lines += "v 0 0 0\n";
  const std::string bomb = Gzip(lines);
  EXPECT_LT(bomb.size(), lines.size() / 500);
  EXPECT_EQ(LoadMeshFromBytes(bomb, {.max_decompressed_bytes = 1 << 20}).status().code(),
            absl::StatusCode::kResourceExhausted);
}

TEST(MeshLoaderGzipTest, CorruptOrTruncatedGzipNamesTheOffset) {
  const std::string gz = Gzip(ReadTestMesh("cube.obj"));
  const absl::Status cut = LoadMeshFromBytes(gz.substr(0, gz.size() / 2)).status();
  EXPECT_EQ(cut.code(), absl::StatusCode::kInvalidArgument) << cut;
  EXPECT_THAT(cut.message(), AllOf(HasSubstr("gzip byte offset"), HasSubstr("truncated"),
                                   HasSubstr("upload the whole .gz file")));
  std::string bad = gz;
  bad[12] = static_cast<char>(bad[12] ^ 0x55);
  bad[13] = static_cast<char>(bad[13] ^ 0xAA);
  const absl::Status corrupt = LoadMeshFromBytes(bad).status();
  EXPECT_EQ(corrupt.code(), absl::StatusCode::kInvalidArgument) << corrupt;
  EXPECT_THAT(corrupt.message(), HasSubstr("gzip byte offset")) << corrupt;
  const absl::Status empty = LoadMeshFromBytes(Gzip("")).status();
  EXPECT_THAT(empty.message(), HasSubstr("decompresses to an empty file"));
  // gzip inside gzip is not unpacked twice.
  EXPECT_THAT(LoadMeshFromBytes(Gzip(gz)).status().message(),
              HasSubstr("holds gzip data again; compress the mesh file once"));
  const absl::Status trailing = LoadMeshFromBytes(gz + "junk").status();
  EXPECT_THAT(trailing.message(), HasSubstr("data after the end of the gzip stream"));
}

}  // namespace
}  // namespace graspd
