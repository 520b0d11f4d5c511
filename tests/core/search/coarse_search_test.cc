// The exhaustive coarse search (coarse_search.h) that budget planning and --init coarse start
// from.
#include "core/search/coarse_search.h"

#include <algorithm>
#include <limits>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/search/search_test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::BundledHierarchy;
using ::testing::HasSubstr;

// The coarse search is exact: its first grasp is the best of every m-tuple of the top level,
// found here by brute force, and the rest follow in non-increasing theta.
TEST(CoarseSearch, FirstGraspIsTheBestTupleOfTheTopLevel) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  const HierarchyLevel& top = h.level(h.num_levels() - 1);
  for (double r : {0.133, 0.5}) {
    SolverParameters params;
    params.reach_bound = r;
    QualityEvaluator evaluator;
    LevelObjective objective(top.contacts, params, &evaluator);
    auto grasps = BestCoarseGrasps(top, objective, /*seed=*/3, /*count=*/8);
    ASSERT_TRUE(grasps.ok()) << grasps.status();
    ASSERT_EQ(grasps->size(), 8u);

    QualityEvaluator brute_evaluator;
    LevelObjective brute(top.contacts, params, &brute_evaluator);
    double best = -std::numeric_limits<double>::infinity();
    const int n = top.contacts.num_faces();
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) {
        for (int c = b + 1; c < n; ++c) {
          if (!top.contacts.usable(a) || !top.contacts.usable(b) || !top.contacts.usable(c)) {
            continue;
          }
          best = std::max(best, brute.Evaluate(GraspFaces{a, b, c}).theta);
        }
      }
    }
    double previous = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < grasps->size(); ++i) {
      const double theta = brute.Evaluate((*grasps)[i]).theta;
      if (i == 0) {
        EXPECT_EQ(theta, best) << "r=" << r;
      }
      EXPECT_LE(theta, previous) << "r=" << r << " grasp " << i;
      previous = theta;
    }
    // Bounds settle most tuples without a hull.
    EXPECT_LT(objective.counters().full_evaluations, brute.counters().full_evaluations / 4);
  }
}

TEST(CoarseSearch, TooManyTuplesIsAClearFailedPrecondition) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  params.contacts = 6;  // C(100, 6) ~ 1.2e9 tuples
  auto starts = CoarseStarts(h, params, 0, kCoarseStarts);
  EXPECT_EQ(starts.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(starts.status().message()), HasSubstr("use init random or kmeans"));
}

}  // namespace
}  // namespace graspd
