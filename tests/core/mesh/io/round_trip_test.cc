// A mesh written in every format with full precision and read back is the same mesh, bit for
// bit: the bundled fandisk (coordinates such as 16.104799 that floats cannot tell apart) and a
// random soup far from the origin (translated by 1e9, where 32-bit floats keep no detail).
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "core/mesh/io/obj_reader.h"
#include "core/mesh/io/off_reader.h"
#include "core/mesh/io/ply_reader.h"
#include "core/mesh/io/soup_to_mesh.h"
#include "core/mesh/io/stl_reader.h"
#include "gtest/gtest.h"
#include "tests/core/mesh/io/reader_test_util.h"
#include "tests/core/mesh/io/soup_writers.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using testing::PlyEncoding;

PolygonSoup Fandisk() {
  std::ifstream in(graspd::testing::TestDataPath("meshes/fandisk.obj"), std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  absl::StatusOr<PolygonSoup> soup = ReadObj(bytes.str());
  EXPECT_TRUE(soup.ok()) << soup.status();
  return soup.ok() ? *std::move(soup) : PolygonSoup{};
}

PolygonSoup RandomSoupFarAway(int triangles) {
  std::mt19937_64 random(1);
  std::uniform_real_distribution<double> offset(-1.0, 1.0);
  PolygonSoup soup;
  for (int i = 0; i < 3 * triangles; ++i) {
    soup.vertices.push_back(Vec3(1e9 + offset(random), -1e9 + offset(random), offset(random)));
  }
  for (int t = 0; t < triangles; ++t) {
    for (int k = 0; k < 3; ++k) soup.corners.push_back(3 * t + k);
    soup.EndPolygon();
  }
  return soup;
}

// What an STL file holds for a soup: every corner a vertex of its own.
PolygonSoup Unshared(const PolygonSoup& soup) {
  PolygonSoup out;
  for (int64_t i = 0; i < soup.num_polygons(); ++i) {
    for (int32_t v : soup.polygon(i)) {
      out.corners.push_back(static_cast<int32_t>(out.vertices.size()));
      out.vertices.push_back(soup.vertices[v]);
    }
    out.EndPolygon();
  }
  return out;
}

// The same triangles, face for face, corner for corner, bit for bit (vertex numbering may
// differ: joined STL corners are numbered in the order the faces use them).
void ExpectSameTriangles(const PolygonSoup& a, const PolygonSoup& b) {
  absl::StatusOr<SoupMesh> ma = MeshFromPolygonSoup(a);
  absl::StatusOr<SoupMesh> mb = MeshFromPolygonSoup(b);
  ASSERT_TRUE(ma.ok()) << ma.status();
  ASSERT_TRUE(mb.ok()) << mb.status();
  ASSERT_EQ(ma->mesh.num_faces(), mb->mesh.num_faces());
  for (int f = 0; f < ma->mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(ma->mesh.vertices[ma->mesh.faces[f][k]], mb->mesh.vertices[mb->mesh.faces[f][k]])
          << "face " << f << " corner " << k;
    }
  }
  EXPECT_EQ(ma->joined_vertices - mb->joined_vertices,
            ma->input_vertices - mb->input_vertices - (ma->unused_vertices - mb->unused_vertices));
}

void ExpectEveryFormatRoundTrips(const PolygonSoup& soup) {
  ASSERT_GT(soup.num_polygons(), 0);
  auto ok = [](absl::StatusOr<PolygonSoup> read) {
    EXPECT_TRUE(read.ok()) << read.status();
    return read.ok() ? *std::move(read) : PolygonSoup{};
  };
  EXPECT_TRUE(testing::SameSoup(ok(ReadObj(testing::WriteObjText(soup))), soup)) << "OBJ";
  EXPECT_TRUE(testing::SameSoup(ok(ReadOff(testing::WriteOffText(soup))), soup)) << "OFF";
  for (PlyEncoding encoding :
       {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian, PlyEncoding::kBinaryBigEndian}) {
    EXPECT_TRUE(testing::SameSoup(ok(ReadPly(testing::WritePly(soup, encoding))), soup))
        << "PLY " << static_cast<int>(encoding);
  }
  const PolygonSoup stl = ok(ReadStl(testing::WriteAsciiStl(soup)));
  EXPECT_TRUE(testing::SameSoup(stl, Unshared(soup))) << "ASCII STL";
  // STL repeats shared corners; joining them gives the mesh of the original back.
  ExpectSameTriangles(stl, soup);
}

TEST(RoundTripTest, FandiskThroughEveryFormat) { ExpectEveryFormatRoundTrips(Fandisk()); }

TEST(RoundTripTest, FarFromTheOriginThroughEveryFormat) {
  ExpectEveryFormatRoundTrips(RandomSoupFarAway(500));
}

TEST(RoundTripTest, FloatCoordinatesThroughBinaryFormats) {
  PolygonSoup soup = Fandisk();
  for (Vec3& p : soup.vertices) {
    for (int k = 0; k < 3; ++k) p[k] = testing::RoundedToFloat(p[k]);
  }
  absl::StatusOr<PolygonSoup> stl = ReadStl(testing::WriteBinaryStl(soup));
  ASSERT_TRUE(stl.ok()) << stl.status();
  EXPECT_TRUE(testing::SameSoup(*stl, Unshared(soup)));
  ExpectSameTriangles(*stl, soup);
  absl::StatusOr<PolygonSoup> ply =
      ReadPly(testing::WritePly(soup, PlyEncoding::kBinaryBigEndian, /*float_coordinates=*/true));
  ASSERT_TRUE(ply.ok()) << ply.status();
  EXPECT_TRUE(testing::SameSoup(*ply, soup));
}

}  // namespace
}  // namespace graspd
