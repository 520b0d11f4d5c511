// Two-finger plans with soft-finger contacts: the pinch grasps a parallel-jaw gripper makes. With
// point contacts m = 2 can never be force-closed; with soft fingers every bundled mesh has one,
// and the solver (every level, the coarse search, the budget) finds it.
#include <string>

#include "core/quality/objective.h"
#include "core/search/multilevel_solver.h"
#include "core/search/solver_parameters.h"
#include "gtest/gtest.h"
#include "tests/core/search/search_test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::BundledHierarchy;

SolverParameters Pinch(double reach_bound) {
  SolverParameters params;
  params.contacts = 2;
  params.reach_bound = reach_bound;
  params.friction.contact_model = ContactModel::kSoftFinger;  // gamma: the default 0.05
  return params;
}

class SoftFingerPlan : public ::testing::TestWithParam<std::string> {};

// Single random-start runs at the service's defaults (r = 0.5), several seeds.
TEST_P(SoftFingerPlan, TwoFingerRunsEndForceClosedAndReachable) {
  const MeshHierarchy& h = BundledHierarchy(GetParam());
  const SolverParameters params = Pinch(0.5);
  ASSERT_TRUE(ValidateSolverParameters(params).ok());
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    auto run = SolveMultilevel(h, params, {.seed = seed});
    ASSERT_TRUE(run.ok()) << run.status();
    EXPECT_TRUE(run->final_grasp.force_closed) << GetParam() << " seed " << seed;
    EXPECT_TRUE(run->final_grasp.reachable) << GetParam() << " seed " << seed;
    EXPECT_EQ(run->final_grasp.faces.size(), 2u);
  }
}

// The same faces with point contacts score exactly 0: the torsional wrenches are what close them.
TEST_P(SoftFingerPlan, PointContactsCannotHoldThePinch) {
  const MeshHierarchy& h = BundledHierarchy(GetParam());
  auto run = SolveMultilevel(h, Pinch(0.5), {.seed = 1});
  ASSERT_TRUE(run.ok()) << run.status();
  ASSERT_TRUE(run->final_grasp.force_closed);
  FrictionModel point = Pinch(0.5).friction;
  point.contact_model = ContactModel::kPoint;
  const GraspReport& g = run->final_grasp;
  const GraspMetrics metrics = EvaluateGraspMetrics(g.contacts_N, g.normals, point, 0.5, 4.0);
  EXPECT_FALSE(metrics.force_closed);
  EXPECT_EQ(metrics.q, 0.0);
}

// At the paper's tighter r = 0.133 (fingers at most 0.266 apart) a random start can end in an
// open grasp; the exhaustive coarse start finds a closed pinch on every mesh.
TEST_P(SoftFingerPlan, CoarseStartFindsAPinchAtTheTightReachBound) {
  const MeshHierarchy& h = BundledHierarchy(GetParam());
  auto run = SolveMultilevel(h, Pinch(0.133), {.init = InitMethod::kCoarseBest});
  ASSERT_TRUE(run.ok()) << run.status();
  EXPECT_TRUE(run->final_grasp.force_closed) << GetParam();
  EXPECT_TRUE(run->final_grasp.reachable) << GetParam();
  EXPECT_LE(run->final_grasp.reachability, 0.133);
}

INSTANTIATE_TEST_SUITE_P(BundledMeshes, SoftFingerPlan,
                         ::testing::Values("stanford-bunny.obj", "fandisk.obj", "spot.obj",
                                           "homer.obj"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param.substr(0, info.param.find('.'));
                           std::erase(name, '-');
                           return name;
                         });

}  // namespace
}  // namespace graspd
