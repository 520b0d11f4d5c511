// MeshHierarchy::Build (Eq. 3), per-level data and face matching (Eq. 5), and the level
// simplifier it uses (SimplifyByEdgeCollapse).
#include "core/hierarchy/mesh_hierarchy.h"

#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "core/hierarchy/edge_collapse.h"
#include "core/mesh/contact_surface.h"
#include "core/mesh/mesh_loader.h"
#include "gtest/gtest.h"
#include "tests/core/hierarchy/test_meshes.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using testing::ConsistentlyOriented;
using testing::CountBoundaryEdges;
using testing::Icosphere;
using testing::LoadTestMesh;
using testing::SignedVolume6;
using testing::Torus;

// Eq. 3 face targets, computed independently of the implementation.
int64_t Eq3Target(int64_t f0, int u, int64_t o, int l) {
  return std::llround(
      static_cast<double>(f0) *
      std::pow(static_cast<double>(o) / static_cast<double>(f0), static_cast<double>(l) / u));
}

// Each coarse level must land within 10 % (+2 faces) of its target; the simplifier aims
// at the target from above, so it also must not undershoot by more than 2 faces.
constexpr double kRelTolerance = 0.10;

const MeshHierarchy& CachedHierarchy(const std::string& name) {
  static auto* cache = new std::map<std::string, MeshHierarchy>();
  auto it = cache->find(name);
  if (it == cache->end()) {
    absl::StatusOr<MeshHierarchy> h = MeshHierarchy::Build(LoadTestMesh(name), HierarchyOptions{});
    if (!h.ok()) {
      ADD_FAILURE() << h.status();
      std::abort();
    }
    it = cache->emplace(name, *std::move(h)).first;
  }
  return it->second;
}

class TestMeshHierarchy : public ::testing::TestWithParam<std::string> {};

TEST_P(TestMeshHierarchy, FaceCountsFollowEq3) {
  const TriangleMesh mesh = LoadTestMesh(GetParam());
  const MeshHierarchy& h = CachedHierarchy(GetParam());
  const HierarchyOptions& opt = h.options();
  ASSERT_EQ(opt.coarsening_steps, 4);
  ASSERT_EQ(opt.top_faces, 100);
  EXPECT_EQ(h.num_levels(), 5) << h.stop_reason();
  EXPECT_FALSE(h.stopped_early());
  EXPECT_EQ(h.level(0).target_faces, mesh.num_faces());
  for (int l = 1; l < h.num_levels(); ++l) {
    const int64_t target = Eq3Target(mesh.num_faces(), 4, 100, l);
    EXPECT_EQ(h.level(l).target_faces, target) << "level " << l;
    const int64_t got = h.level(l).mesh_N.num_faces();
    EXPECT_LE(got, target * (1 + kRelTolerance) + 2) << "level " << l;
    EXPECT_GE(got, target - 2) << "level " << l;
  }
  EXPECT_EQ(h.level(h.num_levels() - 1).target_faces, 100);
}

TEST_P(TestMeshHierarchy, LevelZeroIsTheNormalisedInput) {
  const TriangleMesh mesh = LoadTestMesh(GetParam());
  const MeshHierarchy& h = CachedHierarchy(GetParam());
  const HierarchyLevel& l0 = h.level(0);
  ASSERT_EQ(l0.mesh_N.faces, mesh.faces);
  ASSERT_EQ(l0.mesh_N.num_vertices(), mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    ASSERT_EQ(l0.mesh_N.vertices[v], h.frame().ToNormalized(mesh.vertices[v]));
  }
  const NormalizingFrame expected = ComputeNormalizingFrame(mesh);
  EXPECT_EQ(h.frame().center, expected.center);
  EXPECT_EQ(h.frame().scale, expected.scale);
  // Level 0's own matching frame is the identity in its normalised frame.
  EXPECT_LT(l0.matching_frame.center.norm(), 1e-12);
  EXPECT_NEAR(l0.matching_frame.scale, 1.0, 1e-12);
  EXPECT_EQ(l0.contacts.num_faces(), mesh.num_faces());
}

TEST_P(TestMeshHierarchy, CoarseLevelsAreCleanAndInLevelZerosFrame) {
  const MeshHierarchy& h = CachedHierarchy(GetParam());
  for (int l = 1; l < h.num_levels(); ++l) {
    SCOPED_TRACE(l);
    const HierarchyLevel& level = h.level(l);
    EXPECT_EQ(level.contacts.num_faces(), level.mesh_N.num_faces());
    EXPECT_EQ(level.contacts.num_usable(), level.mesh_N.num_faces());
    EXPECT_TRUE(ConsistentlyOriented(level.mesh_N));
    EXPECT_GT(SignedVolume6(level.mesh_N), 0.0);
    // A coarse approximation stays roughly where level 0 is (unit ball about the origin)...
    for (const Vec3& v : level.mesh_N.vertices) EXPECT_LT(v.norm(), 1.2);
    EXPECT_LT(level.matching_frame.center.norm(), 0.3);  // the vertex mean moves as detail goes
    EXPECT_GT(level.matching_frame.scale, 0.7);
    EXPECT_LT(level.matching_frame.scale, 1.2);
    // ...but its matching frame is its own (Eq. 5): recomputed from its mesh.
    const NormalizingFrame own = ComputeNormalizingFrame(level.mesh_N);
    EXPECT_EQ(level.matching_frame.center, own.center);
    EXPECT_EQ(level.matching_frame.scale, own.scale);
  }
}

TEST_P(TestMeshHierarchy, MatchingALevelOntoItselfIsTheIdentity) {
  const MeshHierarchy& h = CachedHierarchy(GetParam());
  for (int l = 0; l < h.num_levels(); ++l) {
    const HierarchyLevel& level = h.level(l);
    int mismatches = 0;
    for (int f = 0; f < level.contacts.num_faces(); ++f) {
      if (!level.contacts.usable(f)) continue;
      const Vec6 key = MatchingKey(level.contacts, level.matching_frame, f);
      const int got = level.matcher.Nearest(key);
      if (got != f) {
        // Only allowed for an exact duplicate key, and then the lowest index wins.
        const Vec6 other = MatchingKey(level.contacts, level.matching_frame, got);
        EXPECT_EQ(other, key) << "level " << l << " face " << f << " -> " << got;
        EXPECT_LT(got, f);
        ++mismatches;
      }
    }
    EXPECT_EQ(mismatches, 0) << "level " << l;
  }
}

TEST_P(TestMeshHierarchy, MatchDownFindsTheNearestUsableFace) {
  const MeshHierarchy& h = CachedHierarchy(GetParam());
  for (int fine = 0; fine + 1 < h.num_levels(); ++fine) {
    const HierarchyLevel& f = h.level(fine);
    const HierarchyLevel& c = h.level(fine + 1);
    const int step = std::max(1, c.contacts.num_faces() / 60);
    double worst = 0.0;
    for (int cf = 0; cf < c.contacts.num_faces(); cf += step) {
      const Vec6 key = MatchingKey(c.contacts, c.matching_frame, cf);
      const int got = h.MatchDown(fine, cf);
      ASSERT_GE(got, 0);
      ASSERT_LT(got, f.contacts.num_faces());
      EXPECT_TRUE(f.contacts.usable(got));
      // Brute force over the finer level.
      double best = std::numeric_limits<double>::infinity();
      for (int g = 0; g < f.contacts.num_faces(); ++g) {
        if (!f.contacts.usable(g)) continue;
        best = std::min(best, (MatchingKey(f.contacts, f.matching_frame, g) - key).norm());
      }
      const double d = (MatchingKey(f.contacts, f.matching_frame, got) - key).norm();
      EXPECT_DOUBLE_EQ(d, best) << "level " << fine << " coarse face " << cf;
      worst = std::max(worst, d);
    }
    // Near in 6-D: a matched face has a similar normal and position.
    EXPECT_LT(worst, 1.0) << "level " << fine;
  }
}

INSTANTIATE_TEST_SUITE_P(Meshes, TestMeshHierarchy,
                         ::testing::Values("stanford-bunny.obj", "homer.obj", "spot.obj",
                                           "fandisk.obj"),
                         [](const auto& info) {
                           std::string n = info.param.substr(0, info.param.find('.'));
                           for (char& ch : n) {
                             if (ch == '-') ch = '_';
                           }
                           return n;
                         });

TEST(MeshHierarchyTest, BuildsFromTheProductionLoadersBunny) {
  const std::string bytes =
      testing::ReadFileOrDie(testing::TestDataPath("meshes/stanford-bunny.obj"));
  absl::StatusOr<LoadedMesh> loaded = LoadMeshFromBytes(bytes, {.format = MeshFormat::kObj});
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const TriangleMesh reference = LoadTestMesh("stanford-bunny.obj");
  ASSERT_EQ(loaded->mesh.num_faces(), reference.num_faces());
  absl::StatusOr<MeshHierarchy> h = MeshHierarchy::Build(loaded->mesh, {});
  ASSERT_TRUE(h.ok()) << h.status();
  EXPECT_EQ(h->num_levels(), 5) << h->stop_reason();
  // Same frame and the same level-0 faces (corner positions) as the reference reading.
  const MeshHierarchy& ref = CachedHierarchy("stanford-bunny.obj");
  EXPECT_TRUE(h->frame().center.isApprox(ref.frame().center, 1e-12));
  EXPECT_NEAR(h->frame().scale, ref.frame().scale, 1e-12 * ref.frame().scale);
  for (int f = 0; f < reference.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_LT((h->level(0).mesh_N.vertices[h->level(0).mesh_N.faces[f][k]] -
                 ref.level(0).mesh_N.vertices[reference.faces[f][k]])
                    .norm(),
                1e-12)
          << "face " << f;
    }
  }
}

TEST(MeshHierarchyTest, CubeCannotBeCoarsened) {
  absl::StatusOr<MeshHierarchy> h = MeshHierarchy::Build(LoadTestMesh("cube.obj"), {});
  ASSERT_TRUE(h.ok()) << h.status();
  EXPECT_EQ(h->num_levels(), 1);
  EXPECT_TRUE(h->stopped_early());
  EXPECT_FALSE(h->stop_reason().empty());
  EXPECT_EQ(h->level(0).mesh_N.num_faces(), 12);
  // Even with a tiny top, 12 faces cannot go much below: the simplifier stops early.
  absl::StatusOr<MeshHierarchy> h4 =
      MeshHierarchy::Build(LoadTestMesh("cube.obj"), {.coarsening_steps = 2, .top_faces = 4});
  ASSERT_TRUE(h4.ok()) << h4.status();
  EXPECT_LE(h4->num_levels(), 3);
  for (int l = 1; l < h4->num_levels(); ++l) {
    EXPECT_GE(h4->level(l).mesh_N.num_faces(), 4);
    EXPECT_GT(SignedVolume6(h4->level(l).mesh_N), 0.0);
  }
}

TEST(MeshHierarchyTest, StopsEarlyWhenTheTargetIsUnreachable) {
  // Ten disjoint tetrahedra: none can lose a face, so no coarser level exists.
  TriangleMesh tets;
  for (int k = 0; k < 10; ++k) {
    const int32_t b = static_cast<int32_t>(tets.vertices.size());
    const Vec3 o(3.0 * k, 0, 0);
    tets.vertices.insert(tets.vertices.end(), {o + Vec3(0, 0, 0), o + Vec3(1, 0, 0),
                                               o + Vec3(0, 1, 0), o + Vec3(0, 0, 1)});
    tets.faces.insert(
        tets.faces.end(),
        {{b, b + 2, b + 1}, {b, b + 1, b + 3}, {b, b + 3, b + 2}, {b + 1, b + 2, b + 3}});
  }
  ASSERT_GT(SignedVolume6(tets), 0.0);
  absl::StatusOr<MeshHierarchy> h =
      MeshHierarchy::Build(tets, {.coarsening_steps = 2, .top_faces = 10});
  ASSERT_TRUE(h.ok()) << h.status();
  EXPECT_EQ(h->num_levels(), 1);
  EXPECT_TRUE(h->stopped_early());
  EXPECT_FALSE(h->stop_reason().empty());
}

TEST(MeshHierarchyTest, ManyStepsDownToATetrahedronStayValid) {
  // From 320 faces to 4 in 20 steps: the last targets (a handful of faces) may be unreachable
  // for a sphere; whatever is built must follow Eq. 3 and shrink level by level.
  absl::StatusOr<MeshHierarchy> h =
      MeshHierarchy::Build(Icosphere(2), {.coarsening_steps = 20, .top_faces = 4});
  ASSERT_TRUE(h.ok()) << h.status();
  EXPECT_GE(h->num_levels(), 10);
  EXPECT_EQ(h->stopped_early(), !h->stop_reason().empty());
  for (int l = 1; l < h->num_levels(); ++l) {
    EXPECT_LT(h->level(l).mesh_N.num_faces(), h->level(l - 1).mesh_N.num_faces());
    EXPECT_LE(h->level(l).mesh_N.num_faces(), h->level(l).target_faces * 1.1 + 2);
    EXPECT_GT(SignedVolume6(h->level(l).mesh_N), 0.0);
  }
}

TEST(MeshHierarchyTest, SmallMeshesAndZeroStepsKeepOnlyLevelZero) {
  absl::StatusOr<MeshHierarchy> h0 =
      MeshHierarchy::Build(Icosphere(3), {.coarsening_steps = 0, .top_faces = 100});
  ASSERT_TRUE(h0.ok());
  EXPECT_EQ(h0->num_levels(), 1);
  EXPECT_FALSE(h0->stopped_early());
  absl::StatusOr<MeshHierarchy> small =
      MeshHierarchy::Build(Icosphere(1), {.coarsening_steps = 4, .top_faces = 100});
  ASSERT_TRUE(small.ok());
  EXPECT_EQ(small->num_levels(), 1);  // 80 <= 100 faces
}

TEST(MeshHierarchyTest, RejectsBadOptionsAndMeshes) {
  const TriangleMesh sphere = Icosphere(1);
  EXPECT_EQ(MeshHierarchy::Build(sphere, {.coarsening_steps = -1}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MeshHierarchy::Build(sphere, {.coarsening_steps = 21}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MeshHierarchy::Build(sphere, {.top_faces = 3}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MeshHierarchy::Build(TriangleMesh{}, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(MeshHierarchyTest, KeepsDegenerateLevelZeroFacesButNeverUsesThem) {
  TriangleMesh mesh = Icosphere(3);
  mesh.faces.push_back({0, 0, 1});  // degenerate, index 1280
  absl::StatusOr<MeshHierarchy> h = MeshHierarchy::Build(mesh, {});
  ASSERT_TRUE(h.ok()) << h.status();
  EXPECT_EQ(h->level(0).mesh_N.num_faces(), 1281);
  EXPECT_FALSE(h->level(0).contacts.usable(1280));
  ASSERT_GE(h->num_levels(), 2);
  for (int cf = 0; cf < h->level(1).contacts.num_faces(); ++cf) {
    EXPECT_NE(h->MatchDown(0, cf), 1280);
  }
}

TEST(MeshHierarchyTest, ByteSizeGrowsWithTheMesh) {
  absl::StatusOr<MeshHierarchy> a = MeshHierarchy::Build(Icosphere(2), {});
  absl::StatusOr<MeshHierarchy> b = MeshHierarchy::Build(Icosphere(4), {});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_GT(a->ByteSize(), 320u * 100);
  EXPECT_GT(b->ByteSize(), 4 * a->ByteSize());
}

// Every face usable, every vertex used, an oriented edge-manifold.
void ExpectCleanMesh(const TriangleMesh& m) {
  std::vector<bool> used(m.vertices.size(), false);
  for (const auto& f : m.faces) {
    for (int32_t v : f) used[v] = true;
  }
  for (size_t v = 0; v < used.size(); ++v) EXPECT_TRUE(used[v]) << "unused vertex " << v;
  EXPECT_EQ(ContactSurface(m).num_usable(), m.num_faces());
  EXPECT_TRUE(ConsistentlyOriented(m));
}

// V - E + F of a mesh with every edge in one or two faces.
int64_t EulerCharacteristic(const TriangleMesh& m) {
  const int64_t boundary = CountBoundaryEdges(m);
  const int64_t edges = (3 * static_cast<int64_t>(m.num_faces()) + boundary) / 2;
  return m.num_vertices() - edges + m.num_faces();
}

TEST(EdgeCollapseTest, ClosedSphereReachesTargetAndStaysASphere) {
  const TriangleMesh sphere = Icosphere(4);  // 5120 faces
  for (int64_t target : {2000, 500, 100}) {
    EdgeCollapseStats stats;
    absl::StatusOr<TriangleMesh> out = SimplifyByEdgeCollapse(sphere, target, &stats);
    ASSERT_TRUE(out.ok()) << out.status();
    EXPECT_LE(out->num_faces(), target);
    EXPECT_GE(out->num_faces(), target - 1);
    ExpectCleanMesh(*out);
    EXPECT_EQ(CountBoundaryEdges(*out), 0);
    EXPECT_EQ(EulerCharacteristic(*out), 2);
    EXPECT_GT(SignedVolume6(*out), 0.0);
    for (const Vec3& v : out->vertices) EXPECT_NEAR(v.norm(), 1.0, 0.15);
    EXPECT_EQ(stats.collapses, (sphere.num_faces() - out->num_faces()) / 2);
    EXPECT_GE(stats.passes, 1);
  }
}

TEST(EdgeCollapseTest, OpenMeshKeepsItsBorderAndOrientation) {
  const TriangleMesh sphere = Icosphere(4);
  TriangleMesh cap;
  cap.vertices = sphere.vertices;  // unused vertices stay: the result is compact
  for (const auto& f : sphere.faces) {
    const Vec3 c = (sphere.vertices[f[0]] + sphere.vertices[f[1]] + sphere.vertices[f[2]]) / 3;
    if (c.z() > 0.2) cap.faces.push_back(f);
  }
  const int64_t target = cap.num_faces() / 5;
  absl::StatusOr<TriangleMesh> out = SimplifyByEdgeCollapse(cap, target);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_LE(out->num_faces(), target);
  EXPECT_GE(out->num_faces(), target - 1);
  ExpectCleanMesh(*out);
  EXPECT_GT(CountBoundaryEdges(*out), 0);
  EXPECT_EQ(EulerCharacteristic(*out), 1);  // still a disc
  const ContactSurface s(*out);
  for (int f = 0; f < s.num_faces(); ++f) EXPECT_LT(s.inward_normal(f).dot(s.midpoint(f)), 0.0);
}

TEST(EdgeCollapseTest, TorusKeepsItsHole) {
  absl::StatusOr<TriangleMesh> out = SimplifyByEdgeCollapse(Torus(40, 20), 400);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_LE(out->num_faces(), 400);
  EXPECT_GE(out->num_faces(), 399);
  ExpectCleanMesh(*out);
  EXPECT_EQ(EulerCharacteristic(*out), 0);
  EXPECT_GT(SignedVolume6(*out), 0.0);
}

TEST(EdgeCollapseTest, IsDeterministic) {
  const TriangleMesh mesh = LoadTestMesh("spot.obj");
  absl::StatusOr<TriangleMesh> a = SimplifyByEdgeCollapse(mesh, 1000);
  absl::StatusOr<TriangleMesh> b = SimplifyByEdgeCollapse(mesh, 1000);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->faces, b->faces);
  EXPECT_EQ(a->vertices, b->vertices);
}

// Above 100k faces a pass may split its scans and costs with a second thread: same mesh.
TEST(EdgeCollapseTest, SecondThreadGivesTheSameMesh) {
  const TriangleMesh mesh = Torus(320, 160);  // 102,400 faces
  const std::atomic<bool> free{true};
  EdgeCollapseStats one_stats, two_stats;
  absl::StatusOr<TriangleMesh> one = SimplifyByEdgeCollapse(mesh, 10000, &one_stats);
  absl::StatusOr<TriangleMesh> two =
      SimplifyByEdgeCollapse(mesh, 10000, &two_stats, {.second_core_free = &free});
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(one->faces, two->faces);
  EXPECT_EQ(one->vertices, two->vertices);
  EXPECT_EQ(one_stats.passes, two_stats.passes);
  EXPECT_GE(one->num_faces(), 9999);
}

TEST(EdgeCollapseTest, TetrahedraCannotLoseAFace) {
  TriangleMesh tet;
  tet.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  tet.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  absl::StatusOr<TriangleMesh> out = SimplifyByEdgeCollapse(tet, 4);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->num_faces(), 4);
  // An octahedron goes down to a tetrahedron at most, never to a flat double triangle.
  absl::StatusOr<TriangleMesh> oct = SimplifyByEdgeCollapse(testing::Octahedron(), 4);
  ASSERT_TRUE(oct.ok()) << oct.status();
  EXPECT_GE(oct->num_faces(), 4);
  ExpectCleanMesh(*oct);
  EXPECT_EQ(EulerCharacteristic(*oct), 2);
}

TEST(EdgeCollapseTest, RefusesBadTargetsAndNonManifoldInput) {
  EXPECT_EQ(SimplifyByEdgeCollapse(Icosphere(1), 3).status().code(),
            absl::StatusCode::kInvalidArgument);
  TriangleMesh bad = Icosphere(1);
  bad.faces.push_back({0, 1, 99});
  EXPECT_EQ(SimplifyByEdgeCollapse(bad, 10).status().code(), absl::StatusCode::kInvalidArgument);
  TriangleMesh doubled = Icosphere(2);
  doubled.faces.push_back(doubled.faces[0]);  // a directed edge used twice: CGAL repairs it
  EXPECT_EQ(SimplifyByEdgeCollapse(doubled, 100).status().code(),
            absl::StatusCode::kFailedPrecondition);
  // ...and the hierarchy still builds its levels from it, by CGAL.
  absl::StatusOr<MeshHierarchy> h = MeshHierarchy::Build(doubled, {.coarsening_steps = 2});
  ASSERT_TRUE(h.ok()) << h.status();
  EXPECT_EQ(h->num_levels(), 3) << h->stop_reason();
}

TEST(EdgeCollapseTest, CgalBuildsTheSameKindOfHierarchy) {
  // The comparison path: the same Eq. 3 targets, met as closely.
  const TriangleMesh mesh = LoadTestMesh("spot.obj");
  absl::StatusOr<MeshHierarchy> fast = MeshHierarchy::Build(mesh, {});
  absl::StatusOr<MeshHierarchy> cgal =
      MeshHierarchy::Build(mesh, {.simplifier = LevelSimplifier::kCgal});
  ASSERT_TRUE(fast.ok() && cgal.ok());
  ASSERT_EQ(fast->num_levels(), cgal->num_levels());
  for (int l = 1; l < fast->num_levels(); ++l) {
    EXPECT_EQ(fast->level(l).target_faces, cgal->level(l).target_faces);
    EXPECT_NEAR(fast->level(l).mesh_N.num_faces(), cgal->level(l).mesh_N.num_faces(), 2);
  }
}

}  // namespace
}  // namespace graspd
