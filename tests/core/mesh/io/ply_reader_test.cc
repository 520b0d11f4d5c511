#include "core/mesh/io/ply_reader.h"

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/mesh/io/reader_test_util.h"
#include "tests/core/mesh/io/soup_writers.h"

namespace graspd {
namespace {

using testing::AppendBinary;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::PlyEncoding;
using testing::Polygons;
using Polygon = std::vector<int32_t>;

PolygonSoup ReadOrFail(absl::string_view bytes) {
  absl::StatusOr<PolygonSoup> soup = ReadPly(bytes);
  EXPECT_TRUE(soup.ok()) << soup.status();
  return soup.ok() ? *std::move(soup) : PolygonSoup{};
}

std::string Error(absl::string_view bytes) {
  absl::StatusOr<PolygonSoup> soup = ReadPly(bytes);
  EXPECT_FALSE(soup.ok());
  EXPECT_EQ(soup.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(soup.status().message());
}

constexpr char kAsciiTriangle[] =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";

TEST(PlyReaderTest, ReadsAsciiVerticesAndFaces) {
  const PolygonSoup soup = ReadOrFail(kAsciiTriangle);
  EXPECT_THAT(soup.vertices, ElementsAre(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)));
  EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2}));
}

TEST(PlyReaderTest, TheMagicIsTakenInAnyCase) {
  std::string text = kAsciiTriangle;
  text.replace(0, 3, "plY");
  EXPECT_THAT(Polygons(ReadOrFail(text)), ElementsAre(Polygon{0, 1, 2}));
}

TEST(PlyReaderTest, AsciiDecimalsAreReadExactlyWhateverTheDeclaredType) {
  // Declared float, written with 17 digits: the double the digits name, not a float.
  const PolygonSoup soup = ReadOrFail(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n0.10000000000000001 16.104799 -1.2345678901234567e-300\n");
  EXPECT_EQ(soup.vertices[0], Vec3(0.1, 16.104799, -1.2345678901234567e-300));
}

// A binary PLY whose x, y, z are of `type` and whose face list is `count_type value_type`,
// with an extra element before and after and extra properties of every type in between.
std::string BinaryWithTypes(const std::string& type, const std::string& count_type,
                            const std::string& value_type, bool big) {
  std::string out = absl::StrCat(
      "ply\r\nformat ", big ? "binary_big_endian" : "binary_little_endian",
      " 1.0\r\ncomment every type\r\nobj_info made by hand\r\n"
      "element material 2\r\nproperty uchar red\r\nproperty list ushort double weights\r\n"
      "element vertex 3\r\nproperty char c0\r\nproperty ",
      type, " x\r\nproperty uchar c1\r\nproperty short c2\r\nproperty ", type,
      " y\r\nproperty ushort c3\r\nproperty int c4\r\nproperty uint c5\r\nproperty ", type,
      " z\r\nproperty float c6\r\nproperty double c7\r\nproperty list int float normals\r\n"
      "element face 2\r\nproperty int8 flags\r\nproperty list ",
      count_type, " ", value_type,
      " vertex_indices\r\nproperty list uint8 uint8 other\r\n"
      "element edge 1\r\nproperty int32 a\r\nproperty int32 b\r\nend_header\r\n");
  // materials: red, weights (2 doubles; then none)
  AppendBinary<uint8_t>(out, 1, big);
  AppendBinary<uint16_t>(out, 2, big);
  AppendBinary<double>(out, 0.5, big);
  AppendBinary<double>(out, 0.25, big);
  AppendBinary<uint8_t>(out, 2, big);
  AppendBinary<uint16_t>(out, 0, big);
  const int xyz[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  auto coordinate = [&](int value) {
    if (type == "char" || type == "int8") AppendBinary<int8_t>(out, value, big);
    if (type == "uchar" || type == "uint8") AppendBinary<uint8_t>(out, value, big);
    if (type == "short" || type == "int16") AppendBinary<int16_t>(out, value, big);
    if (type == "ushort" || type == "uint16") AppendBinary<uint16_t>(out, value, big);
    if (type == "int" || type == "int32") AppendBinary<int32_t>(out, value, big);
    if (type == "uint" || type == "uint32") AppendBinary<uint32_t>(out, value, big);
    if (type == "float" || type == "float32") AppendBinary<float>(out, value + 0.5f, big);
    if (type == "double" || type == "float64") AppendBinary<double>(out, value + 0.1, big);
  };
  for (const auto& p : xyz) {
    AppendBinary<int8_t>(out, -1, big);
    coordinate(p[0]);
    AppendBinary<uint8_t>(out, 200, big);
    AppendBinary<int16_t>(out, -300, big);
    coordinate(p[1]);
    AppendBinary<uint16_t>(out, 60000, big);
    AppendBinary<int32_t>(out, -70000, big);
    AppendBinary<uint32_t>(out, 4000000000u, big);
    coordinate(p[2]);
    AppendBinary<float>(out, 1.5f, big);
    AppendBinary<double>(out, 2.5, big);
    AppendBinary<int32_t>(out, 1, big);
    AppendBinary<float>(out, 1.0f, big);
  }
  auto index = [&](int value, const std::string& t) {
    if (t == "char" || t == "int8") AppendBinary<int8_t>(out, value, big);
    if (t == "uchar" || t == "uint8") AppendBinary<uint8_t>(out, value, big);
    if (t == "short" || t == "int16") AppendBinary<int16_t>(out, value, big);
    if (t == "ushort" || t == "uint16") AppendBinary<uint16_t>(out, value, big);
    if (t == "int" || t == "int32") AppendBinary<int32_t>(out, value, big);
    if (t == "uint" || t == "uint32") AppendBinary<uint32_t>(out, value, big);
  };
  for (const auto& face : std::vector<std::vector<int>>{{0, 1, 2}, {2, 1, 0, 1}}) {
    AppendBinary<int8_t>(out, 7, big);
    index(static_cast<int>(face.size()), count_type);
    for (int v : face) index(v, value_type);
    AppendBinary<uint8_t>(out, 1, big);
    AppendBinary<uint8_t>(out, 9, big);
  }
  AppendBinary<int32_t>(out, 0, big);
  AppendBinary<int32_t>(out, 1, big);
  return out;
}

TEST(PlyReaderTest, ReadsEveryPropertyTypeInBothByteOrders) {
  const std::vector<std::string> types = {"char",  "uchar",  "short",   "ushort", "int",   "uint",
                                          "float", "double", "int8",    "uint8",  "int16", "uint16",
                                          "int32", "uint32", "float32", "float64"};
  for (bool big : {false, true}) {
    for (const std::string& type : types) {
      SCOPED_TRACE(type + (big ? " big-endian" : " little-endian"));
      const PolygonSoup soup = ReadOrFail(BinaryWithTypes(type, "uchar", "int", big));
      const bool is_float = type == "float" || type == "float32";
      const bool is_double = type == "double" || type == "float64";
      const double offset = is_float ? 0.5 : is_double ? 0.1 : 0.0;
      EXPECT_THAT(soup.vertices,
                  ElementsAre(Vec3(0, 0, 0).array() + offset, Vec3(1, 0, 0).array() + offset,
                              Vec3(0, 1, 0).array() + offset));
      EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2}, Polygon{2, 1, 0, 1}));
    }
  }
}

TEST(PlyReaderTest, ListLengthsAndIndicesOfEveryIntegerType) {
  for (const char* count_type : {"char", "uchar", "short", "ushort", "int", "uint"}) {
    for (const char* value_type : {"int8", "uint8", "int16", "uint16", "int32", "uint32"}) {
      SCOPED_TRACE(absl::StrCat(count_type, " ", value_type));
      const PolygonSoup soup = ReadOrFail(BinaryWithTypes("float", count_type, value_type, true));
      EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2}, Polygon{2, 1, 0, 1}));
    }
  }
}

TEST(PlyReaderTest, VertexIndexIsAnAcceptedNameForTheFaceList) {
  std::string text = kAsciiTriangle;
  text.replace(text.find("vertex_indices"), 14, "vertex_index");
  EXPECT_THAT(Polygons(ReadOrFail(text)), ElementsAre(Polygon{0, 1, 2}));
}

TEST(PlyReaderTest, AsciiExtraElementsAndPropertiesAreIgnored) {
  const PolygonSoup soup = ReadOrFail(
      "ply\nformat ascii 1.0\ncomment x\nelement camera 1\nproperty float view\n"
      "element vertex 3\nproperty uchar red\nproperty double z\nproperty list uchar float n\n"
      "property double y\nproperty double x\nelement face 2\nproperty list uint int "
      "vertex_indices\nproperty uchar flag\nend_header\n9.5\n\n255 3 2 0.5 0.5 2 1\n0 1 0 2 0\n"
      "7 3 0 0 0\n  3 0 1 2 1 \n4 2 1 0 1 0\n");
  EXPECT_THAT(soup.vertices, ElementsAre(Vec3(1, 2, 3), Vec3(0, 2, 1), Vec3(0, 0, 3)));
  EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2}, Polygon{2, 1, 0, 1}));
}

TEST(PlyReaderTest, AsciiRecordsMustHaveExactlyTheirValues) {
  const std::string text = kAsciiTriangle;
  // The header and the first two vertices.
  const std::string start = text.substr(0, text.size() - 14);
  EXPECT_THAT(Error(absl::StrCat(start, "1 0\n3 0 1 2\n")),
              HasSubstr("PLY line 12 (vertex 2): the record ends before property `z`"));
  EXPECT_THAT(Error(absl::StrCat(start, "1 0 0 7\n3 0 1 2\n")),
              HasSubstr("PLY line 12 (vertex 2): more values than the 3 properties"));
  EXPECT_THAT(Error(absl::StrCat(start, "1 q 0\n3 0 1 2\n")),
              HasSubstr("PLY line 12 (vertex 2): `q` (property `y`) is not a number"));
  EXPECT_THAT(Error(absl::StrCat(text, "5 5 5\n")),
              HasSubstr("PLY line 14: `5 5 5` after the last record"));
  EXPECT_THAT(Error(absl::StrCat(start, "0 1 0\n3 0 1 2.0\n")),
              HasSubstr("not a number of its integer type"));
  EXPECT_THAT(Error(absl::StrCat(start, "0 1 0\n256 0 1 2\n")),
              HasSubstr("`256` (property `vertex_indices`) is not a number of its integer type"));
  EXPECT_THAT(Error(absl::StrCat(start, "0 1 0\n3 0 1 3\n")),
              HasSubstr("PLY line 13 (face 0): face 0 refers to vertex 3, but there are 3 "
                        "vertices (0-based indices)"));
  EXPECT_THAT(Error(absl::StrCat(start, "0 1 0\n9 0 1 2\n")), HasSubstr("a list of 9 values"));
}

TEST(PlyReaderTest, HeaderErrorsNameTheLine) {
  EXPECT_THAT(Error("plyx\n"), HasSubstr("PLY header line 1: a PLY file starts with a line `ply`"));
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nelement vertex 3\n"),
              HasSubstr("PLY header is incomplete: no `end_header` line"));
  EXPECT_THAT(Error("ply\nformat utf16 1.0\nend_header\n"),
              HasSubstr("PLY header line 2: the format `utf16`"));
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nelement vertex 2x\nend_header\n"),
              HasSubstr("the count `2x` of element `vertex` is not a non-negative decimal"));
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nelement vertex -2\nend_header\n"),
              HasSubstr("not a non-negative decimal"));
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
              HasSubstr("PLY header line 3: a property before any element"));
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float16 x\nend_header\n"),
              HasSubstr("PLY header line 4: expected `property <type> <name>`"));
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nelement vertex 1\nproperty\x02ply\nend_header\n"),
              HasSubstr("PLY header line 4: `property\\x02ply` is not a PLY header line"));
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty "
                    "float y\nend_header\n0 0\n"),
              HasSubstr("PLY header line 3: the `vertex` element needs scalar properties x, y"));
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nelement face 1\nend_header\n"),
              HasSubstr("there is no `vertex` element"));
  EXPECT_THAT(Error("ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                    "property float y\nproperty float z\nelement face 0\nproperty list float "
                    "int vertex_indices\nend_header\n"),
              HasSubstr("a list length must be an integer"));
  EXPECT_THAT(Error("ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                    "property float y\nproperty float z\nelement face 0\nproperty list uchar "
                    "float vertex_indices\nend_header\n"),
              HasSubstr("vertex indices must be integers"));
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float "
                    "y\nproperty float z\nelement face 0\nproperty uchar n\nend_header\n"),
              HasSubstr("the `face` element needs a list property `vertex_indices`"));
  // end_header glued to the data or to a property (both crashed assimp).
  EXPECT_THAT(Error("ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                    "property float y\nproperty float z\nend_header\x01\x02"),
              HasSubstr("PLY byte offset 104: end_header is not followed by a line break"));
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nelement vertex 0\nproperty list uchar int "
                    "vertex_indices*end_header\n"),
              HasSubstr("PLY byte offset 77: end_header does not start a line of its own"));
}

TEST(PlyReaderTest, ASecondCoordinateOrFaceListIsAnError) {
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float "
                    "x\nend_header\n"),
              HasSubstr("PLY header line 5: element `vertex` has a second `x` property"));
}

TEST(PlyReaderTest, AHeaderOfManyIgnoredPropertiesIsReadInLinearTime) {
  std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex 1\n";
  for (int i = 0; i < 200000; ++i) header += "property uchar p\n";
  header += "property float x\nproperty float y\nproperty float z\nend_header\n";
  std::string file = header + std::string(200000, '\0');
  for (int k = 0; k < 3; ++k) AppendBinary<float>(file, 1.0f, false);
  EXPECT_THAT(ReadOrFail(file).vertices, ElementsAre(Vec3(1, 1, 1)));
}

TEST(PlyReaderTest, HostileCountsAreRefusedBeforeAllocating) {
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\nproperty double x\n"
      "property double y\nproperty double z\nend_header\n";
  EXPECT_THAT(Error(header + std::string(48, '\0')),
              HasSubstr("PLY header: the element counts need at least 4.8e+10 bytes of data, "
                        "but only 48 follow the header"));
  // A count that overflows every integer type.
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nelement vertex 99999999999999999999\nproperty float "
                    "x\nend_header\n"),
              HasSubstr("is not a non-negative decimal integer"));
  // More vertices than an index can name.
  EXPECT_THAT(Error("ply\nformat binary_little_endian 1.0\nelement vertex 3000000000\nproperty "
                    "uchar x\nproperty uchar y\nproperty uchar z\nend_header\n"),
              HasSubstr("3000000000 vertices, more than 2^31 - 1"));
  // An element of no properties costs no bytes, whatever its count: it is not looped over.
  EXPECT_TRUE(ReadPly("ply\nformat binary_little_endian 1.0\nelement nothing 9000000000000000000\n"
                      "element vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
                      "end_header\n")
                  .ok());
  // ASCII: two characters per value at least.
  EXPECT_THAT(Error("ply\nformat ascii 1.0\nelement vertex 1000\nproperty float x\nproperty float "
                    "y\nproperty float z\nend_header\n0 0 0\n"),
              HasSubstr("the element counts need at least 6000 bytes"));
}

TEST(PlyReaderTest, AListLongerThanTheFileIsRefusedBeforeReading) {
  std::string file =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n";
  const size_t data = file.size();
  for (int k = 0; k < 9; ++k) AppendBinary<float>(file, static_cast<float>(k), true);
  AppendBinary<int32_t>(file, 2147483647, true);
  AppendBinary<int32_t>(file, 0, true);
  EXPECT_EQ(Error(file), absl::StrCat("PLY byte offset ", data + 36,
                                      " (face 0): a list of 2147483647 values of 4 bytes does not "
                                      "fit in the 4 bytes left; the file is truncated, or its "
                                      "element counts or list lengths are wrong: upload the "
                                      "whole file or fix them"));
  file.resize(data + 36);
  AppendBinary<int32_t>(file, -1, true);
  EXPECT_THAT(Error(file), HasSubstr("the list `vertex_indices` has the negative length -1"));
}

TEST(PlyReaderTest, BinaryErrorsNameTheByteOffset) {
  std::string file =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float "
      "y\nproperty float z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n";
  const size_t data = file.size();
  for (int k = 0; k < 9; ++k) AppendBinary<float>(file, static_cast<float>(k), false);
  AppendBinary<uint8_t>(file, 3, false);
  for (uint32_t v : {0u, 1000000u, 2u}) AppendBinary<uint32_t>(file, v, false);
  EXPECT_EQ(Error(file), absl::StrCat("PLY byte offset ", data + 36 + 1 + 4,
                                      " (face 0): face 0 refers to vertex 1000000, but there are "
                                      "3 vertices (0-based indices)"));
  std::string nan = file;
  const float not_a_number = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + data + 16, &not_a_number, 4);
  EXPECT_THAT(Error(nan), HasSubstr(absl::StrCat("PLY byte offset ", data + 16,
                                                 " (vertex 1): a non-finite coordinate")));
}

TEST(PlyReaderTest, BinaryTrailingBytesAreIgnored) {
  PolygonSoup soup = testing::OctahedronSoup();
  const std::string file = testing::WritePly(soup, PlyEncoding::kBinaryLittleEndian) + "\n\n";
  EXPECT_TRUE(testing::SameSoup(ReadOrFail(file), soup));
}

TEST(PlyReaderTest, RoundTripsInEveryEncodingAreBitExact) {
  const PolygonSoup soup = testing::OctahedronSoup();
  for (PlyEncoding encoding :
       {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian, PlyEncoding::kBinaryBigEndian}) {
    SCOPED_TRACE(static_cast<int>(encoding));
    EXPECT_TRUE(testing::SameSoup(ReadOrFail(testing::WritePly(soup, encoding)), soup));
  }
}

TEST(PlyReaderTest, GzipDataIsRecognised) {
  EXPECT_THAT(Error("\x1f\x8b\x08"), HasSubstr("compressed data: decompress it first"));
}

TEST(PlyReaderTest, EveryTruncationOfABinaryFileIsAnError) {
  for (PlyEncoding encoding : {PlyEncoding::kBinaryLittleEndian, PlyEncoding::kBinaryBigEndian}) {
    const std::string file = testing::WritePly(testing::OctahedronSoup(), encoding);
    EXPECT_EQ(testing::ReadEveryPrefix(
                  file, [](absl::string_view b) { return ReadPly(b); }, "PLY "),
              0);
  }
}

TEST(PlyReaderTest, TruncatedAsciiFilesAreErrorsUnlessOnlyTheLastDigitsOrLineEndAreCut) {
  const std::string file = testing::WritePly(testing::OctahedronSoup(), PlyEncoding::kAscii);
  const int accepted = testing::ReadEveryPrefix(
      file, [](absl::string_view b) { return ReadPly(b); }, "PLY ");
  // "3 0 3 5\n" cut after its last index (the line end gone) still has every value.
  EXPECT_EQ(accepted, 1);
}

}  // namespace
}  // namespace graspd
