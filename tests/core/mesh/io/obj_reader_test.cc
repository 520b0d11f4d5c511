#include "core/mesh/io/obj_reader.h"

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/mesh/io/reader_test_util.h"
#include "tests/core/mesh/io/soup_writers.h"

namespace graspd {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::Polygons;
using Polygon = std::vector<int32_t>;

constexpr char kSquare[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

PolygonSoup ReadOrFail(absl::string_view bytes) {
  absl::StatusOr<PolygonSoup> soup = ReadObj(bytes);
  EXPECT_TRUE(soup.ok()) << soup.status();
  return soup.ok() ? *std::move(soup) : PolygonSoup{};
}

std::string Error(absl::string_view bytes) {
  absl::StatusOr<PolygonSoup> soup = ReadObj(bytes);
  EXPECT_FALSE(soup.ok());
  EXPECT_EQ(soup.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(soup.status().message());
}

TEST(ObjReaderTest, ReadsVerticesAndFacesInFileOrder) {
  const PolygonSoup soup = ReadOrFail(std::string(kSquare) + "f 1 2 3\nf 1 3 4\n");
  EXPECT_THAT(soup.vertices,
              ElementsAre(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)));
  EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2}, Polygon{0, 2, 3}));
}

TEST(ObjReaderTest, FaceTokensOfEveryFormCountOnlyTheirVertex) {
  const PolygonSoup soup =
      ReadOrFail(std::string(kSquare) + "vt 0 0\nvn 0 0 1\nf 1/1 2/1/1 3//1 4\n");
  EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2, 3}));
}

TEST(ObjReaderTest, MalformedFaceTokensAreErrors) {
  for (const char* face :
       {"f 1/ 2 3", "f 1/x 2 3", "f 1//x 2 3", "f 1/1/1/1 2 3", "f a 2 3", "f 1.5 2 3"}) {
    SCOPED_TRACE(face);
    EXPECT_THAT(Error(std::string(kSquare) + face + "\n"), HasSubstr("OBJ line 5: face corner"));
  }
}

TEST(ObjReaderTest, NegativeIndicesCountBackFromTheVerticesReadSoFar) {
  const PolygonSoup soup =
      ReadOrFail("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 1 1 0\nf -3 -1 -2\nf 1 -1/2 -2//3\n");
  EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2}, Polygon{1, 3, 2}, Polygon{0, 3, 2}));
}

TEST(ObjReaderTest, IndicesOutOfRangeAreErrorsNamingTheLine) {
  EXPECT_EQ(Error(std::string(kSquare) + "v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n# cube\n"
                                         "f 1 2 3\nf 1 3 4\nf 0 1 2\n"),
            "OBJ line 12: face index 0 is out of range (1-based indices, 8 vertices so far)");
  EXPECT_THAT(Error(std::string(kSquare) + "f 1 2 5\n"),
              HasSubstr("OBJ line 5: face index 5 is out of range (1-based indices, 4 vertices "
                        "so far)"));
  EXPECT_THAT(Error(std::string(kSquare) + "f -5 1 2\n"), HasSubstr("face index -5 is out"));
  // A vertex defined later does not count yet.
  EXPECT_THAT(Error("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n"),
              HasSubstr("OBJ line 3: face index 3 is out of range"));
}

TEST(ObjReaderTest, NGonsAreKeptWhole) {
  const PolygonSoup soup = ReadOrFail(
      "v 1 0 0\nv 0.3 0.9 0\nv -0.8 0.6 0\nv -0.8 -0.6 0\nv 0.3 -0.9 0\nv 0 0 1\nf 1 2 3 4 5\n"
      "f 6 1 2\n");
  EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2, 3, 4}, Polygon{5, 0, 1}));
}

TEST(ObjReaderTest, FacesOfFewerThanThreeVerticesAreErrors) {
  EXPECT_EQ(Error(std::string(kSquare) + "f 1 2\n"),
            "OBJ line 5: a face of 2 vertex indices has no triangles; an `f` statement needs at "
            "least 3");
  EXPECT_THAT(Error(std::string(kSquare) + "f\n"), HasSubstr("a face of 0 vertex indices"));
}

TEST(ObjReaderTest, OtherStatementsAndCommentsAreIgnored) {
  const PolygonSoup soup = ReadOrFail(
      "# a comment\nmtllib cube.mtl\no cube\ng side\nusemtl red\ns 1\n" + std::string(kSquare) +
      "vt 0.5 0.5\nvn 0 0 1\nvp 0.1\nl 1 2\np 3\nf 1 2 3 # first half\n  # indented comment\n"
      "cstype bezier\nf 1 3 4\n");
  EXPECT_EQ(soup.vertices.size(), 4u);
  EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2}, Polygon{0, 2, 3}));
}

TEST(ObjReaderTest, LinesEndAtCrlfOrCrAndAByteOrderMarkIsSkipped) {
  const std::string lf = std::string(kSquare) + "f 1 2 3\nf 1 3 4\n";
  const PolygonSoup expected = ReadOrFail(lf);
  std::string crlf, cr;
  for (char c : lf) {
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    cr += c == '\n' ? '\r' : c;
  }
  EXPECT_TRUE(testing::SameSoup(ReadOrFail(crlf), expected));
  EXPECT_TRUE(testing::SameSoup(ReadOrFail(cr), expected));
  EXPECT_TRUE(testing::SameSoup(ReadOrFail("\xEF\xBB\xBF" + lf), expected));
  // Errors count CR-ended lines too.
  EXPECT_THAT(Error("v 0 0 0\rv 1 0 0\r\nv 0 1 0\rf 1 2 4\r"), HasSubstr("OBJ line 4:"));
}

TEST(ObjReaderTest, ABackslashContinuesAStatement) {
  const PolygonSoup soup = ReadOrFail(std::string(kSquare) + "f 1 2 \\\n 3 4\nf 1 \\\r\n2 3\n");
  EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2, 3}, Polygon{0, 1, 2}));
  // An error in a continued statement names its first line.
  EXPECT_THAT(Error(std::string(kSquare) + "f 1 2 \\\n 9\n"),
              HasSubstr("OBJ line 5: face index 9"));
}

TEST(ObjReaderTest, VertexRecordsNeedThreeFiniteNumbers) {
  EXPECT_EQ(Error("v 1 2\n"), "OBJ line 1: a `v` statement needs 3 coordinates, found 2");
  EXPECT_THAT(Error("v 0 0 0\nv 1 x 0\n"),
              HasSubstr("OBJ line 2: vertex coordinate `x` is not a decimal number"));
  EXPECT_THAT(Error("v 0 0 1e999\n"), HasSubstr("OBJ line 1: vertex coordinate `1e999`"));
  EXPECT_THAT(Error("v nan 0 0\n"), HasSubstr("OBJ line 1: vertex coordinate `nan` is non-finite"));
  EXPECT_THAT(Error("v 0 -inf 0\n"), HasSubstr("non-finite"));
  EXPECT_THAT(Error("v 0 0 0 red\n"), HasSubstr("`red` after the coordinates"));
  // w and vertex colours are numbers after x y z, ignored.
  const PolygonSoup soup = ReadOrFail("v 1 2 3 1.0\nv +4 5 6 0.5 0.5 0.5\n");
  EXPECT_THAT(soup.vertices, ElementsAre(Vec3(1, 2, 3), Vec3(4, 5, 6)));
}

TEST(ObjReaderTest, BytesQuotedInMessagesAreEscaped) {
  EXPECT_EQ(Error(std::string("v 0 0 0\nv\nf 1\0o 4", 16)),
            "OBJ line 2: a `v` statement needs 3 coordinates, found 0");
  EXPECT_EQ(Error(std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1\0o 2 3", 33)),
            "OBJ line 4: face corner `1\\x00o` does not start with an integer vertex index");
}

TEST(ObjReaderTest, CoordinatesAreTheFileDecimalsExactly) {
  const PolygonSoup soup = ReadOrFail("v 16.104799 0.1 -1.0000000000000002\n");
  EXPECT_EQ(soup.vertices[0], Vec3(16.104799, 0.1, -1.0000000000000002));
}

TEST(ObjReaderTest, GzipDataIsRecognised) {
  EXPECT_THAT(Error(std::string("\x1f\x8b\x08\x00\x00\x00\x00\x00", 8)),
              HasSubstr("compressed data: decompress it first"));
}

TEST(ObjReaderTest, AFileWithoutStatementsGivesAnEmptySoup) {
  for (const char* text : {"", "# nothing\n", "\n\n\r\n", "\xEF\xBB\xBF"}) {
    const PolygonSoup soup = ReadOrFail(text);
    EXPECT_TRUE(soup.vertices.empty());
    EXPECT_EQ(soup.num_polygons(), 0);
  }
}

TEST(ObjReaderTest, EveryTruncationIsAShorterSoupOrAClearError) {
  const std::string file =
      "# octahedron\r\n" + testing::WriteObjText(testing::OctahedronSoup()) + "f 1/1/1 -5//2 -4\n";
  const int accepted = testing::ReadEveryPrefix(
      file, [](absl::string_view b) { return ReadObj(b); }, "OBJ line ");
  EXPECT_GT(accepted, 0);
  EXPECT_LT(accepted, static_cast<int>(file.size()));
}

}  // namespace
}  // namespace graspd
