#include "core/mesh/io/off_reader.h"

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

PolygonSoup ReadOrFail(absl::string_view bytes) {
  absl::StatusOr<PolygonSoup> soup = ReadOff(bytes);
  EXPECT_TRUE(soup.ok()) << soup.status();
  return soup.ok() ? *std::move(soup) : PolygonSoup{};
}

std::string Error(absl::string_view bytes) {
  absl::StatusOr<PolygonSoup> soup = ReadOff(bytes);
  EXPECT_FALSE(soup.ok());
  EXPECT_EQ(soup.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(soup.status().message());
}

constexpr char kSquare[] = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";

TEST(OffReaderTest, ReadsVerticesAndFaces) {
  const PolygonSoup soup = ReadOrFail(kSquare);
  EXPECT_THAT(soup.vertices,
              ElementsAre(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)));
  EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{0, 1, 2}, Polygon{0, 2, 3}));
}

TEST(OffReaderTest, VariantsCommentsColoursAndLineEnds) {
  const PolygonSoup expected = ReadOrFail("OFF\n4 1\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  for (const char* text :
       {"\xEF\xBB\xBF"
        "COFF 4 1 0\n0 0 0 255 0 0 255\n1 0 0 0 0 0 1\n1 1 0 0 0 0 1\n"
        "0 1 0 0 0 0 1\n4 0 1 2 3 0.5 0.5 0.5\n",
        "# made by hand\r\nNOFF\r\n\r\n4 1 4 # counts\r\n0 0 0 0 0 1\r\n1 0 0 0 0 1\r\n"
        "1 1 0 0 0 1\r\n0 1 0 0 0 1\r\n# the face\r\n4 0 1 2 3\r\n",
        "4 1 0\r0 0 0\r1 0 0\r1 1 0\r0 1 0\r4  0\t1 2 3",  // no header, CR line ends
        "STCNOFF\n4 1 0\n0 0 0 0 0 1 1 1 1 1 0 0\n1 0 0 0 0 1 1 1 1 1 0 0\n"
        "1 1 0 0 0 1 1 1 1 1 0 0\n0 1 0 0 0 1 1 1 1 1 0 0\n4 0 1 2 3\n\n\n"}) {
    SCOPED_TRACE(text);
    EXPECT_TRUE(testing::SameSoup(ReadOrFail(text), expected));
  }
}

TEST(OffReaderTest, NGonsAreKeptWhole) {
  const PolygonSoup soup = ReadOrFail(
      "OFF\n5 1 0\n1 0 0\n0.3 0.9 0\n-0.8 0.6 0\n-0.8 -0.6 0\n0.3 -0.9 0\n5 4 3 2 1 0\n");
  EXPECT_THAT(Polygons(soup), ElementsAre(Polygon{4, 3, 2, 1, 0}));
}

TEST(OffReaderTest, ErrorsNameTheLineAndWhatWasExpected) {
  EXPECT_EQ(Error("OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 77\n"),
            "OFF line 8: face 1 refers to vertex 77, but there are 4 vertices (0-based indices)");
  EXPECT_THAT(Error("OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 -1 2\n"),
              HasSubstr("face 1 refers to vertex -1"));
  EXPECT_THAT(Error("OFF\n4 2 0\n0 0 0\n1 q 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n"),
              HasSubstr("OFF line 4: vertex 1: `q` is not a number (expected x y z)"));
  EXPECT_THAT(Error("OFF\n4 2 0\n0 0 0\n1 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n"),
              HasSubstr("OFF line 4: vertex 1: `` is not a number"));
  EXPECT_THAT(Error("OFF\n4 2 0\n0 0 0\n1 nan 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n"),
              HasSubstr("OFF line 4: vertex 1: a non-finite coordinate (`nan`)"));
  EXPECT_THAT(Error("OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n4 0 2 3\n"),
              HasSubstr("OFF line 8: face 1 has 3 of the 4 vertex indices it declares"));
  EXPECT_THAT(Error("OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n2 0 2\n"),
              HasSubstr("face 1 has 2 vertices; a face needs at least 3"));
  EXPECT_THAT(Error("OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3M\xcc"
                    "0 2 4\n"),
              HasSubstr("OFF line 8: face 1: `3M\\xcc\\x30` is not a number"));
  EXPECT_THAT(Error("OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3 red\n"),
              HasSubstr("OFF line 8: face 1: `red` after its values is not a number"));
  EXPECT_THAT(Error(std::string(kSquare) + "3 0 1 3\n"),
              HasSubstr("OFF line 9: `3 0 1 3` after the 2 faces the counts declare"));
  EXPECT_THAT(Error("OFF\nfour 2 0\n"), HasSubstr("OFF line 2: the count `four`"));
  EXPECT_THAT(Error("OFF\n-6 -8 0\n"), HasSubstr("OFF line 2: the count `-6` is not a non-neg"));
  EXPECT_THAT(Error("OFF\n4\n"), HasSubstr("OFF line 2: expected the counts"));
  EXPECT_THAT(Error("OFF\n"), HasSubstr("OFF line 1: the file ends before the counts line"));
  EXPECT_THAT(Error(""), HasSubstr("OFF line 1: the file has no header or counts"));
  EXPECT_THAT(Error("PLY\n"), HasSubstr("OFF line 1: expected the header `OFF`"));
  EXPECT_THAT(Error("4OFF\n1 0 0\n"), HasSubstr("the OFF variant `4OFF` is not supported"));
  EXPECT_THAT(Error("OFF BINARY\n"), HasSubstr("binary OFF is not supported"));
  EXPECT_THAT(Error("\x1f\x8b\x08"), HasSubstr("compressed data: decompress it first"));
}

TEST(OffReaderTest, HostileCountsAreRefusedBeforeAllocating) {
  EXPECT_EQ(Error("OFF\n2000000000 0 0\n0 0 0\n"),
            "OFF line 2: 2000000000 vertices and 0 faces need at least 1.2e+10 bytes, but only 6 "
            "follow; the counts are wrong or the file is truncated");
  EXPECT_THAT(Error("OFF\n3 2000000000 0\n0 0 0\n1 0 0\n0 1 0\n"),
              HasSubstr("3 vertices and 2000000000 faces need at least"));
  EXPECT_THAT(Error("OFF\n9223372036854775807 9223372036854775807 0\n"),
              HasSubstr("more than 2^31 - 1"));
  EXPECT_THAT(Error("OFF\n3 9223372036854775807 0\n"), HasSubstr("need at least"));
  EXPECT_THAT(Error("OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n999999999999 0 1 2\n3 0 1 2\n"),
              HasSubstr("face 0 has 3 of the 999999999999 vertex indices it declares"));
}

TEST(OffReaderTest, RoundTripIsBitExact) {
  const PolygonSoup soup = testing::OctahedronSoup();
  EXPECT_TRUE(testing::SameSoup(ReadOrFail(testing::WriteOffText(soup)), soup));
}

TEST(OffReaderTest, EveryTruncationIsAShorterSoupOrAClearError) {
  const std::string file = testing::WriteOffText(testing::OctahedronSoup());
  const int accepted = testing::ReadEveryPrefix(
      file, [](absl::string_view b) { return ReadOff(b); }, "OFF line ");
  // Only the last face line can be cut and still read: after its last index, or inside it
  // ("3 0 3 5" cut to "3 0 3" lacks an index, so that is an error).
  EXPECT_EQ(accepted, 1);
}

}  // namespace
}  // namespace graspd
