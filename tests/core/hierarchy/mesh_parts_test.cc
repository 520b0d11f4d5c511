// NormalizingFrame, FaceAdjacency and ContactSurface: the per-level building blocks.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "core/mesh/contact_surface.h"
#include "core/mesh/face_adjacency.h"
#include "core/mesh/normalizing_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/hierarchy/test_meshes.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using testing::Icosphere;
using testing::Octahedron;
using testing::Torus;

TEST(NormalizingFrameTest, IgnoresUnusedAndDuplicateVertices) {
  TriangleMesh m;
  // Used distinct positions: (0,0,0), (2,0,0), (0,2,0), (0,0,2) -> mean (0.5,0.5,0.5).
  m.vertices = {Vec3(0, 0, 0),   Vec3(2, 0, 0),       Vec3(0, 2, 0),
                Vec3(0, 0, 2),   Vec3(100, 100, 100),  // unused
                Vec3(2, 0, 0),                         // duplicate copy of vertex 1, used
                Vec3(2, 0, 0),                         // duplicate copy, used
                Vec3(-0.0, 0, 0)};                     // -0 == 0: same position as vertex 0, used
  m.faces = {{0, 1, 2}, {0, 2, 3}, {7, 5, 3}, {6, 1, 3}};
  const NormalizingFrame frame = ComputeNormalizingFrame(m);
  EXPECT_NEAR(frame.center.x(), 0.5, 1e-15);
  EXPECT_NEAR(frame.center.y(), 0.5, 1e-15);
  EXPECT_NEAR(frame.center.z(), 0.5, 1e-15);
  // Farthest: (2,0,0) etc. at sqrt(1.5^2 + 0.25 + 0.25).
  EXPECT_NEAR(frame.scale, std::sqrt(2.25 + 0.5), 1e-15);

  const TriangleMesh n = TransformToNormalized(m, frame);
  ASSERT_EQ(n.num_vertices(), m.num_vertices());
  EXPECT_EQ(n.faces, m.faces);
  for (int v = 0; v < m.num_vertices(); ++v) {
    EXPECT_EQ(n.vertices[v], frame.ToNormalized(m.vertices[v]));
    EXPECT_TRUE(frame.ToSource(n.vertices[v]).isApprox(m.vertices[v], 1e-14));
  }
  // In the normalised frame the frame is the identity.
  const NormalizingFrame again = ComputeNormalizingFrame(n);
  EXPECT_LT(again.center.norm(), 1e-15);
  EXPECT_NEAR(again.scale, 1.0, 1e-15);
}

// The mean is summed in ascending (x, y, z) order of the distinct positions; the frame must be
// bit-identical to that sum, also with ties in x, repeats, -0.0 and both signs.
TEST(NormalizingFrameTest, SumsInSortedOrderBitForBit) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coarse(-3, 3);
  std::uniform_real_distribution<double> fine(-1e3, 1e3);
  TriangleMesh m;
  for (int v = 0; v < 3000; ++v) {
    // Few distinct x values (long runs of ties), some exact repeats, some -0.0.
    const double x = v % 5 == 0 ? -0.0 : coarse(rng) * 0.1;
    const double y = v % 7 == 0 ? coarse(rng) : fine(rng);
    const double z = v % 11 == 0 ? 0.0 : fine(rng) * 1e-7;
    m.vertices.emplace_back(x, y, z);
    if (v % 13 == 0) m.vertices.push_back(m.vertices.back());
  }
  for (int v = 0; v + 2 < m.num_vertices(); v += 2) m.faces.push_back({v, v + 1, v + 2});
  std::vector<std::array<double, 3>> points;
  for (const Vec3& p : m.vertices) points.push_back({p.x() + 0.0, p.y() + 0.0, p.z() + 0.0});
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  Vec3 sum = Vec3::Zero();
  for (const auto& p : points) sum += Vec3(p[0], p[1], p[2]);
  const Vec3 center = sum / static_cast<double>(points.size());
  double max_sq = 0.0;
  for (const auto& p : points) {
    max_sq = std::max(max_sq, (Vec3(p[0], p[1], p[2]) - center).squaredNorm());
  }
  const NormalizingFrame frame = ComputeNormalizingFrame(m);
  EXPECT_EQ(frame.center.x(), center.x());
  EXPECT_EQ(frame.center.y(), center.y());
  EXPECT_EQ(frame.center.z(), center.z());
  EXPECT_EQ(frame.scale, std::sqrt(max_sq));
}

TEST(NormalizingFrameTest, MatchesReferenceValuesOfTestMeshes) {
  for (const auto& ref : testing::LoadReferenceMeshes()) {
    SCOPED_TRACE(ref.file);
    const std::string prefix = "meshes/";
    const std::string name =
        ref.file.rfind(prefix, 0) == 0 ? ref.file.substr(prefix.size()) : ref.file;
    const TriangleMesh m = testing::LoadTestMesh(name);
    EXPECT_EQ(m.num_faces(), ref.faces);
    const NormalizingFrame frame = ComputeNormalizingFrame(m);
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(testing::WithinReferenceTolerance(frame.center[i], ref.normalization_center[i]))
          << frame.center.transpose() << " vs " << ref.normalization_center.transpose();
    }
    EXPECT_TRUE(testing::WithinReferenceTolerance(frame.scale, ref.normalization_scale))
        << frame.scale << " vs " << ref.normalization_scale;
  }
}

TEST(FaceAdjacencyTest, OctahedronFacesShareAVertexWithAllButTheOpposite) {
  const TriangleMesh m = Octahedron();
  const FaceAdjacency adj(m);
  ASSERT_EQ(adj.num_faces(), 8);
  // Face 0 = (+x,+y,+z); its opposite is face 6 = (-y,-x,-z).
  EXPECT_THAT(adj.neighbours(0), ElementsAre(1, 2, 3, 4, 5, 7));
  for (int f = 0; f < 8; ++f) {
    EXPECT_EQ(adj.neighbours(f).size(), 6u) << f;
    EXPECT_TRUE(std::is_sorted(adj.neighbours(f).begin(), adj.neighbours(f).end()));
    EXPECT_EQ(std::count(adj.neighbours(f).begin(), adj.neighbours(f).end(), f), 0);
  }
  const std::vector<bool> all(8, true);
  EXPECT_THAT(adj.Neighbourhood(0, 0, all), ElementsAre(0));
  EXPECT_THAT(adj.Neighbourhood(0, 1, all), ElementsAre(0, 1, 2, 3, 4, 5, 7));
  EXPECT_THAT(adj.Neighbourhood(0, 2, all), ElementsAre(0, 1, 2, 3, 4, 5, 6, 7));
  EXPECT_THAT(adj.Neighbourhood(6, 1, all), ElementsAre(1, 2, 3, 4, 5, 6, 7));

  // Unusable faces are left out but still connect.
  std::vector<bool> usable(8, true);
  usable[0] = false;
  usable[3] = false;
  EXPECT_THAT(adj.Neighbourhood(0, 1, usable), ElementsAre(1, 2, 4, 5, 7));
  EXPECT_THAT(adj.Neighbourhood(0, 2, usable), ElementsAre(1, 2, 4, 5, 6, 7));
  EXPECT_THAT(adj.Neighbourhood(0, 0, usable), ElementsAre());
}

TEST(FaceAdjacencyTest, AFaceThatRepeatsAVertexAddsNoOtherNeighbours) {
  TriangleMesh m = Octahedron();
  // Face 6 shares no vertex with face 0; face 8 repeats one of face 6's vertices.
  const auto opposite = m.faces[6];
  m.faces.push_back({opposite[0], opposite[0], opposite[1]});
  const FaceAdjacency adj(m);
  EXPECT_THAT(adj.neighbours(6), ElementsAre(1, 2, 3, 4, 5, 7, 8));
  EXPECT_THAT(adj.neighbours(8), ElementsAre(1, 2, 3, 5, 6, 7));
}

TEST(FaceAdjacencyTest, StripNeighbourhoodsGrowByDistance) {
  // A strip of quads along x, each split along the diagonal 2k -> 2k+3: vertices 2i (bottom)
  // and 2i+1 (top); faces 2k = (2k, 2k+2, 2k+3) and 2k+1 = (2k, 2k+3, 2k+1).
  TriangleMesh m;
  const int n = 12;
  for (int i = 0; i <= n / 2; ++i) {
    m.vertices.emplace_back(i, 0, 0);
    m.vertices.emplace_back(i, 1, 0);
  }
  for (int i = 0; i < n / 2; ++i) {
    const int32_t a = 2 * i, b = 2 * i + 2, c = 2 * i + 3, d = 2 * i + 1;
    m.faces.push_back({a, b, c});
    m.faces.push_back({a, c, d});
  }
  const FaceAdjacency adj(m);
  const std::vector<bool> all(m.faces.size(), true);
  // Face 5 = (4, 7, 5): vertex 4 is in faces 2, 4; vertex 5 in 2, 3; vertex 7 in 4, 7.
  EXPECT_THAT(adj.neighbours(5), ElementsAre(2, 3, 4, 7));
  EXPECT_THAT(adj.Neighbourhood(5, 1, all), ElementsAre(2, 3, 4, 5, 7));
  // Two steps: via face 3 (vertex 3) faces 0, 1; via 4 (vertex 6) face 6; via 7 (vertex 9) 9.
  EXPECT_THAT(adj.Neighbourhood(5, 2, all), ElementsAre(0, 1, 2, 3, 4, 5, 6, 7, 9));
}

// Reference breadth-first search over an explicitly built vertex-sharing graph.
std::vector<int32_t> NaiveNeighbourhood(const TriangleMesh& m, int face, int eta,
                                        const std::vector<bool>& usable) {
  std::set<int32_t> reached = {face};
  std::vector<int32_t> frontier = {face};
  for (int s = 0; s < eta; ++s) {
    std::vector<int32_t> next;
    for (int32_t f : frontier) {
      for (int g = 0; g < m.num_faces(); ++g) {
        if (reached.count(g)) continue;
        bool share = false;
        for (int32_t a : m.faces[f]) {
          for (int32_t b : m.faces[g]) share |= a == b;
        }
        if (share) {
          reached.insert(g);
          next.push_back(g);
        }
      }
    }
    frontier = next;
  }
  std::vector<int32_t> out;
  for (int32_t f : reached) {
    if (usable[f]) out.push_back(f);
  }
  return out;
}

TEST(FaceAdjacencyTest, NeighbourhoodMatchesNaiveSearch) {
  const TriangleMesh m = Torus(12, 8);
  const FaceAdjacency adj(m);
  std::mt19937 rng(7);
  std::vector<bool> usable(m.faces.size());
  for (size_t f = 0; f < usable.size(); ++f) usable[f] = rng() % 5 != 0;
  std::vector<int32_t> buffer;
  for (int f = 0; f < m.num_faces(); f += 7) {
    for (int eta = 0; eta <= 3; ++eta) {
      const auto expected = NaiveNeighbourhood(m, f, eta, usable);
      EXPECT_THAT(adj.Neighbourhood(f, eta, usable), ElementsAreArray(expected))
          << "face " << f << " eta " << eta;
      adj.NeighbourhoodInto(f, eta, usable, &buffer);
      EXPECT_THAT(buffer, ElementsAreArray(expected));
    }
  }
  // On a regular torus every vertex has 6 faces: each face touches 12 others.
  for (int f = 0; f < m.num_faces(); ++f) EXPECT_EQ(adj.neighbours(f).size(), 12u);
}

TEST(ContactSurfaceTest, MidpointsAndInwardNormals) {
  const TriangleMesh m = Icosphere(2);
  const ContactSurface s(m);
  ASSERT_EQ(s.num_faces(), m.num_faces());
  EXPECT_EQ(s.num_usable(), m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const auto& t = m.faces[f];
    const Vec3& a = m.vertices[t[0]];
    const Vec3& b = m.vertices[t[1]];
    const Vec3& c = m.vertices[t[2]];
    EXPECT_TRUE(s.midpoint(f).isApprox((a + b + c) / 3.0, 1e-15));
    EXPECT_NEAR(s.inward_normal(f).norm(), 1.0, 1e-14);
    EXPECT_TRUE(s.inward_normal(f).isApprox(-(b - a).cross(c - a).normalized(), 1e-14));
    // On a sphere about the origin the inward normal points to the centre.
    EXPECT_LT(s.inward_normal(f).dot(s.midpoint(f).normalized()), -0.99);
    EXPECT_TRUE(s.usable(f));
  }
  EXPECT_EQ(s.adjacency().num_faces(), m.num_faces());
  EXPECT_GT(s.ByteSize(), sizeof(ContactSurface));
}

TEST(ContactSurfaceTest, DegenerateFacesKeepTheirIndexButAreNotUsable) {
  TriangleMesh m = Octahedron();
  m.vertices.emplace_back(2, 0, 0);  // 6: collinear with 0 and 1
  m.faces.push_back({0, 0, 4});      // 8: repeated vertex
  m.faces.push_back({0, 1, 6});      // 9: collinear
  m.faces.push_back({2, 2, 2});      // 10: a point
  const ContactSurface s(m);
  ASSERT_EQ(s.num_faces(), 11);
  EXPECT_EQ(s.num_usable(), 8);
  for (int f = 0; f < 8; ++f) EXPECT_TRUE(s.usable(f));
  for (int f = 8; f < 11; ++f) {
    EXPECT_FALSE(s.usable(f)) << f;
    EXPECT_EQ(s.inward_normal(f), Vec3::Zero());
  }
  EXPECT_TRUE(s.midpoint(9).isApprox(Vec3(2.0 / 3.0, 0, 0)));
  // The degenerate faces connect but never appear.
  for (int32_t g : s.Neighbourhood(0, 2)) EXPECT_LT(g, 8);
  EXPECT_TRUE(s.Neighbourhood(8, 0).empty());
  EXPECT_THAT(s.Neighbourhood(8, 1), ElementsAre(0, 1, 2, 3, 4, 7));
  // A thin but honest sliver stays usable.
  TriangleMesh sliver;
  sliver.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1e-9, 0)};
  sliver.faces = {{0, 1, 2}};
  EXPECT_TRUE(ContactSurface(sliver).usable(0));
}

}  // namespace
}  // namespace graspd
