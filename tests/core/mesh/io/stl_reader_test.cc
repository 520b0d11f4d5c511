#include "core/mesh/io/stl_reader.h"

#include <cstdint>
#include <cstring>
#include <limits>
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
using testing::Polygons;
using Polygon = std::vector<int32_t>;

PolygonSoup ReadOrFail(absl::string_view bytes) {
  absl::StatusOr<PolygonSoup> soup = ReadStl(bytes);
  EXPECT_TRUE(soup.ok()) << soup.status();
  return soup.ok() ? *std::move(soup) : PolygonSoup{};
}

std::string Error(absl::string_view bytes) {
  absl::StatusOr<PolygonSoup> soup = ReadStl(bytes);
  EXPECT_FALSE(soup.ok());
  EXPECT_EQ(soup.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(soup.status().message());
}

// The octahedron with float coordinates, so binary STL holds it exactly.
PolygonSoup FloatOctahedron() {
  PolygonSoup soup = testing::OctahedronSoup();
  for (Vec3& p : soup.vertices) {
    for (int k = 0; k < 3; ++k) p[k] = testing::RoundedToFloat(p[k]);
  }
  return soup;
}

// What an STL reader gives for `soup`: every corner a vertex of its own.
PolygonSoup Unshared(const PolygonSoup& soup) {
  PolygonSoup out;
  for (int32_t v : soup.corners) {
    out.corners.push_back(static_cast<int32_t>(out.vertices.size()));
    out.vertices.push_back(soup.vertices[v]);
    if (out.corners.size() % 3 == 0) out.EndPolygon();
  }
  return out;
}

constexpr char kAsciiTriangle[] =
    "solid part\n"
    "  facet normal 0 0 1\n"
    "    outer loop\n"
    "      vertex 0 0 0\n"
    "      vertex 1 0 0\n"
    "      vertex 0 1 0\n"
    "    endloop\n"
    "  endfacet\n"
    "endsolid part\n";

TEST(StlReaderTest, ReadsAsciiTrianglesOneVertexPerCorner) {
  const PolygonSoup soup = ReadOrFail(kAsciiTriangle);
  EXPECT_THAT(soup.vertices, ElementsAre(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)));
  EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2}));
}

TEST(StlReaderTest, AsciiKeywordsInAnyCaseSeveralSolidsAndPolygons) {
  const PolygonSoup soup = ReadOrFail(
      "\xEF\xBB\xBFSOLID\r\nFACET NORMAL 0 0 1\r\nOUTER LOOP\r\nVERTEX 0 0 0\r\nVERTEX 1 0 0\r\n"
      "VERTEX 1 1 0\r\nVERTEX 0 1 0\r\nENDLOOP\r\nENDFACET\r\nENDSOLID\r\n"
      "solid second one\nfacet normal nan 0 0 outer loop vertex 0 0 1 vertex 1 0 1 vertex 0 1 1 "
      "endloop endfacet endsolid second one\n\n");
  EXPECT_EQ(soup.vertices.size(), 7u);
  EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2, 3}, Polygon{4, 5, 6}));
}

TEST(StlReaderTest, AsciiDecimalsAreExact) {
  std::string text = kAsciiTriangle;
  text.replace(text.find("vertex 1 0 0"), 12, "vertex 0.12345678901234567 1e-300 -16.104799");
  EXPECT_EQ(ReadOrFail(text).vertices[1], Vec3(0.12345678901234567, 1e-300, -16.104799));
}

TEST(StlReaderTest, AsciiErrorsNameTheLineAndWhatWasExpected) {
  auto with = [](const std::string& from, const std::string& to) {
    std::string text = kAsciiTriangle;
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  EXPECT_EQ(Error(with("vertex 1 0 0", "vertex 1 0 banana")),
            "ASCII STL line 5: a vertex that is not three numbers (`banana`)");
  EXPECT_THAT(Error(with("vertex 1 0 0", "vertex 1 0 inf")),
              HasSubstr("ASCII STL line 5: a non-finite coordinate (`inf`)"));
  EXPECT_THAT(Error(with("      vertex 0 1 0\n", "")),
              HasSubstr("ASCII STL line 6: a facet with fewer than 3 vertices (2)"));
  EXPECT_THAT(Error(with("facet normal 0 0 1", "facet 0 0 1")),
              HasSubstr("ASCII STL line 2: a facet without `normal`"));
  EXPECT_THAT(Error(with("endloop", "endlop")),
              HasSubstr("ASCII STL line 7: expected `vertex` or `endloop`, found `endlop`"));
  EXPECT_THAT(Error(with("endfacet", "")),
              HasSubstr("ASCII STL line 9: expected `endfacet` after `endloop`, found `endsolid`"));
  EXPECT_THAT(Error(with("endsolid part\n", "endsolid part\ngarbage\n")),
              HasSubstr("ASCII STL line 10: expected `solid` or the end of the file"));
  EXPECT_THAT(Error("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"),
              HasSubstr("ASCII STL line 5: the file ends inside a facet (incomplete"));
  EXPECT_THAT(Error("solid x\n"), HasSubstr("the file ends inside a solid (incomplete"));
}

TEST(StlReaderTest, ReadsBinaryTrianglesExactly) {
  const PolygonSoup soup = FloatOctahedron();
  EXPECT_TRUE(testing::SameSoup(ReadOrFail(testing::WriteBinaryStl(soup)), Unshared(soup)));
}

TEST(StlReaderTest, ABinaryFileWhoseHeaderStartsWithSolidIsStillBinary) {
  std::string file = testing::WriteBinaryStl(FloatOctahedron());
  std::memcpy(file.data(), "solid binary", 12);
  EXPECT_EQ(ReadOrFail(file).num_polygons(), 8);
}

TEST(StlReaderTest, ABinaryCountThatDoesNotMatchTheSizeIsReportedWithoutAllocating) {
  std::string file = testing::WriteBinaryStl(FloatOctahedron());
  std::string lying = file;
  const uint32_t huge = 0xFFFFFFFFu;
  std::memcpy(lying.data() + 80, &huge, 4);
  EXPECT_EQ(Error(lying),
            "binary STL byte offset 80: the triangle count 4294967295 needs 84 + 50 x 4294967295 "
            "= 214748364834 bytes, but the file has 484; it is truncated or its count is wrong");
  EXPECT_THAT(
      Error(file.substr(0, 483)),
      HasSubstr("the triangle count 8 needs 84 + 50 x 8 = 484 bytes, but the file has 483"));
  EXPECT_THAT(Error(file.substr(0, 50)),
              HasSubstr("binary STL byte offset 0: the file has 50 bytes, fewer than the 84"));
  // Starting with `solid`, a broken binary file is read as ASCII; the message says why.
  std::memcpy(lying.data(), "solid", 5);
  EXPECT_THAT(Error(lying), HasSubstr("(read as ASCII STL: the file starts with `solid` and is "
                                      "not 84 + 50 x 4294967295 bytes"));
}

TEST(StlReaderTest, BinaryNonFiniteCoordinatesNameTheirOffset) {
  std::string file = testing::WriteBinaryStl(FloatOctahedron());
  const float inf = std::numeric_limits<float>::infinity();
  std::memcpy(file.data() + 84 + 50 + 12 + 4, &inf, 4);
  EXPECT_EQ(Error(file), "binary STL byte offset 150 (triangle 1): a non-finite coordinate (inf)");
}

TEST(StlReaderTest, AHeaderWithoutTrianglesIsAnEmptySoup) {
  std::string file(80, ' ');
  AppendBinary<uint32_t>(file, 0, false);
  EXPECT_EQ(ReadOrFail(file).num_polygons(), 0);
}

TEST(StlReaderTest, RoundTripsAreBitExact) {
  const PolygonSoup soup = testing::OctahedronSoup();
  EXPECT_TRUE(testing::SameSoup(ReadOrFail(testing::WriteAsciiStl(soup)), Unshared(soup)));
  const PolygonSoup floats = FloatOctahedron();
  EXPECT_TRUE(testing::SameSoup(ReadOrFail(testing::WriteBinaryStl(floats)), Unshared(floats)));
}

TEST(StlReaderTest, GzipDataIsRecognised) {
  EXPECT_THAT(Error("\x1f\x8b\x08\x08"), HasSubstr("compressed data: decompress it first"));
  // A binary header may start with those bytes too: the size matching the count decides.
  std::string file = testing::WriteBinaryStl(FloatOctahedron());
  file[0] = '\x1f';
  file[1] = '\x8b';
  EXPECT_EQ(ReadOrFail(file).num_polygons(), 8);
}

TEST(StlReaderTest, EveryTruncationOfABinaryFileIsAnError) {
  const std::string file = testing::WriteBinaryStl(FloatOctahedron());
  EXPECT_EQ(testing::ReadEveryPrefix(
                file, [](absl::string_view b) { return ReadStl(b); }, "binary STL byte offset "),
            0);
}

TEST(StlReaderTest, EveryTruncationOfAnAsciiFileBeforeEndsolidIsAnError) {
  const std::string file = testing::WriteAsciiStl(testing::OctahedronSoup());
  const size_t endsolid = file.rfind("endsolid");
  for (size_t n = 0; n < file.size(); ++n) {
    const absl::StatusOr<PolygonSoup> soup = ReadStl(absl::string_view(file.data(), n));
    if (n < endsolid + 8) {
      ASSERT_FALSE(soup.ok()) << n;
      EXPECT_EQ(soup.status().code(), absl::StatusCode::kInvalidArgument);
      EXPECT_THAT(soup.status().message(), HasSubstr("STL")) << n;
    } else {
      ASSERT_TRUE(soup.ok()) << n << ": " << soup.status();
      EXPECT_EQ(soup->num_polygons(), 8);
    }
  }
}

}  // namespace
}  // namespace graspd
