// The paper's baselines: random sampling of reachable grasps and fingertip closing.
#include <limits>

#include "core/baselines/fingertip_closing.h"
#include "core/baselines/random_sampling.h"
#include "core/search/initialization.h"
#include "core/search/level_objective.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/search/search_test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::BundledHierarchy;

TEST(RandomSampling, BestIsReachableAndBoundsDoNotChangeIt) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  params.reach_bound = 0.3;
  SamplingOptions with_bounds{.samples = 3000, .seed = 4};
  SamplingOptions plain = with_bounds;
  plain.use_bounds = false;
  auto a = SampleBestReachable(h, params, with_bounds);
  auto b = SampleBestReachable(h, params, plain);
  ASSERT_TRUE(a.ok() && b.ok()) << a.status() << b.status();
  EXPECT_EQ(a->reachable_samples, 3000);
  EXPECT_GT(a->draws, a->reachable_samples);
  EXPECT_EQ(a->best.faces, b->best.faces);
  EXPECT_EQ(a->best.q, b->best.q);
  EXPECT_LE(a->best.reachability, params.reach_bound);
  EXPECT_EQ(a->best.theta, a->best.q);  // reachable: no penalty
  EXPECT_LT(a->counters.full_evaluations, b->counters.full_evaluations);
  // The reported value is the grasp's exact theta.
  QualityEvaluator evaluator;
  LevelObjective objective(h.level(0).contacts, params, &evaluator);
  EXPECT_EQ(objective.Evaluate(a->best.faces).theta, a->best.theta);
}

TEST(RandomSampling, MoreSamplesNeverWorseWithTheSameSeed) {
  const MeshHierarchy& h = BundledHierarchy("homer.obj");
  SolverParameters params;
  auto few = SampleBestReachable(h, params, {.samples = 200, .seed = 8});
  auto many = SampleBestReachable(h, params, {.samples = 2000, .seed = 8});
  ASSERT_TRUE(few.ok() && many.ok());
  EXPECT_GE(many->best.q, few->best.q);  // the first 200 reachable draws are shared
}

TEST(RandomSampling, ImpossibleBoundEndsWithNotFound) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  params.reach_bound = 1e-9;
  auto r = SampleBestReachable(h, params, {.samples = 10, .max_draws = 5000});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound);
}

TEST(FingertipClosing, ContactsLieOnTheInputMeshAlongTheApproachLines) {
  const MeshHierarchy& h = BundledHierarchy("stanford-bunny.obj");
  SolverParameters params;
  params.reach_bound = 0.33;
  const int top = h.num_levels() - 1;
  const ContactSurface& from = h.level(top).contacts;
  SeededRandom random(2);
  for (int trial = 0; trial < 5; ++trial) {
    auto start = RandomGrasp(from, 3, random);
    auto closed = CloseFingertips(h, params, top, *start);
    ASSERT_TRUE(closed.ok()) << closed.status();
    EXPECT_EQ(closed->missed_contacts, 0);
    const TriangleMesh& mesh = h.level(0).mesh_N;
    for (int i = 0; i < 3; ++i) {
      const int32_t f = closed->grasp.faces[i];
      ASSERT_GE(f, 0);
      const Vec3& a = mesh.vertices[mesh.faces[f][0]];
      const Vec3 n = h.level(0).contacts.inward_normal(f);
      const Vec3& p = closed->grasp.contacts_N[i];
      EXPECT_NEAR(n.dot(p - a), 0.0, 1e-9);  // on the touched face's plane
      // On the approach line through the start midpoint along its normal.
      const Vec3 d = p - from.midpoint((*start)[i]);
      EXPECT_LT(d.cross(from.inward_normal((*start)[i])).norm(), 1e-9);
      EXPECT_EQ(closed->grasp.normals[i], n);
    }
  }
}

}  // namespace
}  // namespace graspd
