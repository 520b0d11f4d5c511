// SimplifyByQuadrics on closed, open, non-manifold and inconsistently oriented inputs.
#include "core/cgal/quadric_simplification.h"

#include <cmath>
#include <vector>

#include "core/mesh/contact_surface.h"
#include "gtest/gtest.h"
#include "tests/core/hierarchy/test_meshes.h"

namespace graspd {
namespace {

using testing::ConsistentlyOriented;
using testing::CountBoundaryEdges;
using testing::Icosphere;
using testing::SignedVolume6;
using testing::Torus;

// Output contract: compact, non-degenerate, in-range indices, consistently oriented.
void ExpectCleanMesh(const TriangleMesh& m) {
  std::vector<bool> used(m.vertices.size(), false);
  for (const auto& f : m.faces) {
    for (int32_t v : f) {
      ASSERT_GE(v, 0);
      ASSERT_LT(v, m.num_vertices());
      used[v] = true;
    }
  }
  for (size_t v = 0; v < used.size(); ++v) EXPECT_TRUE(used[v]) << "unused vertex " << v;
  const ContactSurface s(m);
  EXPECT_EQ(s.num_usable(), m.num_faces());
  EXPECT_TRUE(ConsistentlyOriented(m));
}

TEST(QuadricSimplificationTest, ClosedSphereReachesTarget) {
  const TriangleMesh sphere = Icosphere(4);  // 5120 faces
  for (int64_t target : {2000, 1000, 200, 50}) {
    SCOPED_TRACE(target);
    absl::StatusOr<TriangleMesh> out = SimplifyByQuadrics(sphere, target);
    ASSERT_TRUE(out.ok()) << out.status();
    EXPECT_LE(out->num_faces(), target);
    EXPECT_GE(out->num_faces(), target - 2);
    ExpectCleanMesh(*out);
    EXPECT_EQ(CountBoundaryEdges(*out), 0);
    EXPECT_GT(SignedVolume6(*out), 0.0);
    // Still close to the unit sphere.
    for (const Vec3& v : out->vertices) EXPECT_NEAR(v.norm(), 1.0, 0.15);
  }
}

TEST(QuadricSimplificationTest, TargetAboveFaceCountReturnsTheMesh) {
  const TriangleMesh sphere = Icosphere(1);  // 80 faces
  absl::StatusOr<TriangleMesh> out = SimplifyByQuadrics(sphere, 500);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->num_faces(), 80);
  ExpectCleanMesh(*out);
}

TEST(QuadricSimplificationTest, OpenMeshKeepsBoundary) {
  // An upper hemisphere cap: faces whose centroid has z > 0.2.
  const TriangleMesh sphere = Icosphere(4);
  TriangleMesh cap;
  cap.vertices = sphere.vertices;  // unused vertices stay: the simplifier drops them
  for (const auto& f : sphere.faces) {
    const Vec3 c = (sphere.vertices[f[0]] + sphere.vertices[f[1]] + sphere.vertices[f[2]]) / 3;
    if (c.z() > 0.2) cap.faces.push_back(f);
  }
  ASSERT_GT(CountBoundaryEdges(cap), 0);
  const int64_t target = cap.num_faces() / 5;
  absl::StatusOr<TriangleMesh> out = SimplifyByQuadrics(cap, target);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_LE(out->num_faces(), target);
  EXPECT_GE(out->num_faces(), target - 2);
  ExpectCleanMesh(*out);
  EXPECT_GT(CountBoundaryEdges(*out), 0);
  // Normals still point outward (away from the sphere centre).
  const ContactSurface s(*out);
  for (int f = 0; f < s.num_faces(); ++f) EXPECT_LT(s.inward_normal(f).dot(s.midpoint(f)), 0.0);
}

TEST(QuadricSimplificationTest, TorusKeepsItsHole) {
  const TriangleMesh torus = Torus(64, 32);  // 4096 faces
  absl::StatusOr<TriangleMesh> out = SimplifyByQuadrics(torus, 400);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_LE(out->num_faces(), 400);
  EXPECT_GE(out->num_faces(), 398);
  ExpectCleanMesh(*out);
  // Euler characteristic 0 (genus 1): V - E + F = 0 with E = 3F/2.
  EXPECT_EQ(out->num_vertices() - out->num_faces() * 3 / 2 + out->num_faces(), 0);
  EXPECT_GT(SignedVolume6(*out), 0.0);
}

TEST(QuadricSimplificationTest, RepairsDuplicatedFacesAndDegenerateOnes) {
  TriangleMesh sphere = Icosphere(3);  // 1280 faces
  const int n = sphere.num_faces();
  sphere.faces.push_back(sphere.faces[0]);        // duplicate face: add_face refuses it
  sphere.faces.push_back({1, 1, 2});              // repeated vertex
  sphere.vertices.push_back(sphere.vertices[5]);  // duplicate position, unused
  absl::StatusOr<TriangleMesh> out = SimplifyByQuadrics(sphere, n / 4);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_LE(out->num_faces(), n / 4);
  ExpectCleanMesh(*out);
  EXPECT_GT(SignedVolume6(*out), 0.0);
}

TEST(QuadricSimplificationTest, ReorientsAnInconsistentMeshToTheInputsSense) {
  TriangleMesh sphere = Icosphere(3);
  for (size_t f = 0; f < sphere.faces.size(); f += 3)
    std::swap(sphere.faces[f][1], sphere.faces[f][2]);
  absl::StatusOr<TriangleMesh> out = SimplifyByQuadrics(sphere, 300);
  ASSERT_TRUE(out.ok()) << out.status();
  ExpectCleanMesh(*out);
  EXPECT_GT(SignedVolume6(*out), 0.0);
}

TEST(QuadricSimplificationTest, ClosedMeshStopsAtATetrahedronRatherThanDegenerate) {
  const TriangleMesh sphere = Icosphere(1);
  absl::StatusOr<TriangleMesh> out = SimplifyByQuadrics(sphere, 4);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_GE(out->num_faces(), 4);
  ExpectCleanMesh(*out);
  EXPECT_EQ(CountBoundaryEdges(*out), 0);
}

TEST(QuadricSimplificationTest, RejectsBadTargets) {
  EXPECT_EQ(SimplifyByQuadrics(Icosphere(1), 3).status().code(),
            absl::StatusCode::kInvalidArgument);
  TriangleMesh bad = Icosphere(0);
  bad.faces.push_back({0, 1, 99});
  EXPECT_EQ(SimplifyByQuadrics(bad, 10).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace graspd

namespace graspd {
namespace {

// Large inputs take the two-halves path; its result must be as clean as the serial one.
void ExpectSplitMatchesSerialContract(const TriangleMesh& mesh, int64_t target) {
  QuadricSimplificationStats split_stats, serial_stats;
  absl::StatusOr<TriangleMesh> split = SimplifyByQuadrics(mesh, target, {}, &split_stats);
  absl::StatusOr<TriangleMesh> serial =
      SimplifyByQuadrics(mesh, target, {.allow_parallel_split = false}, &serial_stats);
  ASSERT_TRUE(split.ok()) << split.status();
  ASSERT_TRUE(serial.ok()) << serial.status();
  EXPECT_TRUE(split_stats.split);
  EXPECT_FALSE(serial_stats.split);
  EXPECT_GT(split_stats.cut_edges, 0);
  EXPECT_GT(split_stats.stitched_faces, target);
  EXPECT_LE(split->num_faces(), target);
  EXPECT_GE(split->num_faces(), target - 2);
  ExpectCleanMesh(*split);
  // The stitched cut leaves no crack: same boundary as the serial result (up to a few edges
  // of the input's own holes being simplified differently).
  const int serial_boundary = CountBoundaryEdges(*serial);
  const int split_boundary = CountBoundaryEdges(*split);
  EXPECT_NEAR(split_boundary, serial_boundary, 0.2 * serial_boundary + 2);
  EXPECT_NEAR(SignedVolume6(*split), SignedVolume6(*serial),
              0.01 * std::abs(SignedVolume6(*serial)));
  // Deterministic.
  absl::StatusOr<TriangleMesh> again = SimplifyByQuadrics(mesh, target);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->faces, split->faces);
  EXPECT_EQ(again->vertices, split->vertices);
}

TEST(QuadricSimplificationTest, TwoHalvesPathOnALargeSphere) {
  ExpectSplitMatchesSerialContract(Icosphere(6), 10000);  // 81920 faces
}

TEST(QuadricSimplificationTest, TwoHalvesPathOnTheBunny) {
  ExpectSplitMatchesSerialContract(testing::LoadTestMesh("stanford-bunny.obj"), 13529);
}

}  // namespace
}  // namespace graspd
