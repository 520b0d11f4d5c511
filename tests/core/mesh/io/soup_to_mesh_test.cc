#include "core/mesh/io/soup_to_mesh.h"

#include <cmath>
#include <limits>
#include <vector>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace graspd {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using Face = std::array<int32_t, 3>;

PolygonSoup Soup(std::vector<Vec3> vertices, std::vector<std::vector<int32_t>> polygons) {
  PolygonSoup soup;
  soup.vertices = std::move(vertices);
  for (const auto& polygon : polygons) {
    soup.corners.insert(soup.corners.end(), polygon.begin(), polygon.end());
    soup.EndPolygon();
  }
  return soup;
}

// A regular pentagon and a unit square side by side.
std::vector<Vec3> PentagonAndSquare() {
  std::vector<Vec3> v;
  for (int k = 0; k < 5; ++k) {
    v.emplace_back(std::cos(2 * M_PI * k / 5), std::sin(2 * M_PI * k / 5), 0);
  }
  for (const Vec3& p : {Vec3(3, 0, 0), Vec3(4, 0, 0), Vec3(4, 1, 0), Vec3(3, 1, 0)}) v.push_back(p);
  return v;
}

TEST(SoupToMeshTest, PolygonsAreFanTriangulatedInFileOrder) {
  const auto soup = Soup(PentagonAndSquare(), {{5, 6, 7, 8}, {0, 1, 2, 3, 4}});
  auto m = MeshFromPolygonSoup(soup);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_THAT(m->mesh.faces, ElementsAre(Face{5, 6, 7}, Face{5, 7, 8}, Face{0, 1, 2}, Face{0, 2, 3},
                                         Face{0, 3, 4}));
  EXPECT_EQ(m->mesh.vertices, soup.vertices);
  EXPECT_EQ(m->input_vertices, 9);
  EXPECT_EQ(m->joined_vertices, 0);
  EXPECT_EQ(m->unused_vertices, 0);
  EXPECT_EQ(m->degenerate_faces, 0);
}

TEST(SoupToMeshTest, IdenticalPositionsAreJoinedInFirstSeenOrder) {
  // Two triangles as STL writes them: every corner its own vertex; -0 is the same point as 0.
  const auto soup = Soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, -0.0}},
                         {{0, 1, 2}, {3, 4, 5}});
  auto m = MeshFromPolygonSoup(soup);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_THAT(m->mesh.vertices,
              ElementsAre(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)));
  EXPECT_THAT(m->mesh.faces, ElementsAre(Face{0, 1, 2}, Face{1, 3, 2}));
  EXPECT_EQ(m->input_vertices, 6);
  EXPECT_EQ(m->joined_vertices, 2);
}

TEST(SoupToMeshTest, PositionsOneUlpApartAreNotJoined) {
  const double x = std::nextafter(1.0, 2.0);
  const auto soup = Soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {x, 0, 0}}, {{0, 1, 2}, {0, 3, 2}});
  auto m = MeshFromPolygonSoup(soup);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->mesh.num_vertices(), 4);
  EXPECT_EQ(m->mesh.vertices[3].x(), x);
}

TEST(SoupToMeshTest, UnusedVerticesAreKeptAndCounted) {
  const auto soup = Soup({{9, 9, 9}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{1, 2, 3}});
  auto m = MeshFromPolygonSoup(soup);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->mesh.num_vertices(), 4);
  EXPECT_EQ(m->unused_vertices, 1);
  EXPECT_THAT(m->mesh.faces, ElementsAre(Face{1, 2, 3}));
}

TEST(SoupToMeshTest, DegenerateFacesAreKeptAndCounted) {
  const auto soup = Soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}}, {{0, 1, 2}, {0, 1, 3}});
  auto m = MeshFromPolygonSoup(soup);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->mesh.num_faces(), 2);
  EXPECT_EQ(m->degenerate_faces, 1);
}

TEST(SoupToMeshTest, PolygonsOfFewerThanThreeCornersGiveNoTriangles) {
  const auto soup = Soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0}, {0, 1}, {0, 1, 2}});
  auto m = MeshFromPolygonSoup(soup);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_THAT(m->mesh.faces, ElementsAre(Face{0, 1, 2}));
}

TEST(SoupToMeshTest, RefusesASoupWithoutTriangles) {
  auto m = MeshFromPolygonSoup(Soup({{0, 0, 0}, {1, 0, 0}}, {{0, 1}}));
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(m.status().message(), HasSubstr("no triangles"));
  EXPECT_THAT(MeshFromPolygonSoup(PolygonSoup{}).status().message(), HasSubstr("no triangles"));
}

TEST(SoupToMeshTest, RefusesMoreTrianglesThanTheLimit) {
  const auto soup = Soup(PentagonAndSquare(), {{0, 1, 2, 3, 4}});  // 3 triangles
  EXPECT_TRUE(MeshFromPolygonSoup(soup, {.max_faces = 3}).ok());
  auto m = MeshFromPolygonSoup(soup, {.max_faces = 2});
  EXPECT_EQ(m.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(m.status().message(), HasSubstr("3 triangles, more than the limit of 2"));
}

TEST(SoupToMeshTest, RefusesNonFiniteAndHugeCoordinatesNamingTheVertex) {
  const double inf = std::numeric_limits<double>::infinity();
  auto m = MeshFromPolygonSoup(Soup({{0, 0, 0}, {1, 0, 0}, {0, inf, 0}}, {{0, 1, 2}}));
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(m.status().message(), HasSubstr("vertex 2 (0-based, in file order)"));
  EXPECT_THAT(m.status().message(), HasSubstr("non-finite"));
  m = MeshFromPolygonSoup(Soup({{0, 0, 0}, {2e15, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}));
  EXPECT_THAT(m.status().message(), HasSubstr("vertex 1 (0-based, in file order)"));
  EXPECT_THAT(m.status().message(), HasSubstr("rescale the mesh"));
}

TEST(SoupToMeshTest, RefusesAMeshWhoseEveryFaceIsDegenerate) {
  auto m = MeshFromPolygonSoup(Soup({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}, {2, 1, 0}}));
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(m.status().message(), HasSubstr("all 2 faces are degenerate"));
  EXPECT_THAT(m.status().message(), HasSubstr("span 2 x 0 x 0"));
}

TEST(SoupToMeshTest, TinyButNotFlatMeshesAreKeptInDoubles) {
  // 1e-300 survives in doubles (assimp's floats made this mesh degenerate).
  const double e = 1e-300;
  auto m = MeshFromPolygonSoup(Soup({{e, 0, 0}, {0, e, 0}, {0, 0, e}}, {{0, 1, 2}}));
  // Its cross product underflows to zero: still degenerate, with its extent in the message.
  EXPECT_THAT(m.status().message(), HasSubstr("needs rescaling"));
  // 1e-50 keeps the squared area (1e-200) a double.
  m = MeshFromPolygonSoup(Soup({{1e-50, 0, 0}, {0, 1e-50, 0}, {0, 0, 1e-50}}, {{0, 1, 2}}));
  EXPECT_TRUE(m.ok()) << m.status();
}

}  // namespace
}  // namespace graspd
