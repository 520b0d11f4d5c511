// The exhaustive coarse search (coarse_search.h) that budget planning and --init coarse start
// from.
#include "core/search/coarse_search.h"

#include <algorithm>
#include <limits>
#include <random>
#include <vector>

#include "core/quality/objective.h"
#include "core/search/multilevel_solver.h"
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

// Two contacts of a grasp with R <= r are never farther apart than m r, so the tuples the
// reach-filtered search leaves out could not have been reachable.
TEST(CoarseSearch, ReachablePairDistanceBoundHolds) {
  std::mt19937_64 engine(7);
  std::normal_distribution<double> normal;
  for (int m = 2; m <= kMaxContacts; ++m) {
    SolverParameters params;
    params.contacts = m;
    for (int trial = 0; trial < 2000; ++trial) {
      std::vector<Vec3> points;
      for (int i = 0; i < m; ++i)
        points.push_back(Vec3(normal(engine), normal(engine), 0.1 * normal(engine)));
      params.reach_bound = Reachability(points);
      double widest = 0;
      for (int i = 0; i < m; ++i) {
        for (int j = i + 1; j < m; ++j) widest = std::max(widest, (points[i] - points[j]).norm());
      }
      ASSERT_LE(widest, MaxReachablePairDistance(params) * (1 + 1e-12)) << "m=" << m;
    }
  }
}

// On a finer level with a small r, the search over tuples pairwise within m r is exact too: its
// first grasp is the best such triple by brute force.
TEST(CoarseSearch, ReachFilteredSearchIsExactOnAFinerLevel) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  const HierarchyLevel& level = h.level(h.num_levels() - 2);  // ~500 faces
  SolverParameters params;
  params.reach_bound = 0.133;
  const double d = MaxReachablePairDistance(params);
  QualityEvaluator evaluator;
  LevelObjective objective(level.contacts, params, &evaluator);
  auto grasps =
      BestCoarseGrasps(level, objective, /*seed=*/3, /*count=*/8, kMaxCoarseTuples, nullptr, d);
  ASSERT_TRUE(grasps.ok()) << grasps.status();
  ASSERT_FALSE(grasps->empty());

  QualityEvaluator brute_evaluator;
  LevelObjective brute(level.contacts, params, &brute_evaluator);
  const ContactSurface& s = level.contacts;
  const auto near = [&](int a, int b) { return (s.midpoint(a) - s.midpoint(b)).norm() <= d; };
  double best = -std::numeric_limits<double>::infinity();
  int64_t tuples = 0;
  const int n = s.num_faces();
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (!near(a, b)) continue;
      for (int c = b + 1; c < n; ++c) {
        if (!near(a, c) || !near(b, c) || !s.usable(a) || !s.usable(b) || !s.usable(c)) continue;
        ++tuples;
        best = std::max(best, brute.Evaluate(GraspFaces{a, b, c}).theta);
      }
    }
  }
  ASSERT_GT(tuples, 1000);
  EXPECT_EQ(brute.Evaluate(grasps->front()).theta, best);
  for (const GraspFaces& g : *grasps) {
    EXPECT_TRUE(near(g[0], g[1]) && near(g[0], g[2]) && near(g[1], g[2]));
  }
}

// At r = 0.133 few faces of a finer level are within reach of each other, so the coarse starts
// come from below the top level; at r = 0.5 (or with no finer tuples allowed) from the top.
TEST(CoarseSearch, StartsComeFromTheFinestLevelWithFewEnoughTuples) {
  const MeshHierarchy& h = BundledHierarchy("fandisk.obj");
  const int top = h.num_levels() - 1;
  SolverParameters params;
  params.reach_bound = 0.133;
  auto fine = CoarseStarts(h, params, 0, kCoarseStarts);
  ASSERT_TRUE(fine.ok()) << fine.status();
  EXPECT_LT(fine->level, top);
  EXPECT_EQ(fine->grasps.size(), static_cast<size_t>(kCoarseStarts));
  EXPECT_GT(fine->counters.full_evaluations, 0);
  auto capped = CoarseStarts(h, params, 0, kCoarseStarts, nullptr, /*max_finer_tuples=*/0);
  ASSERT_TRUE(capped.ok()) << capped.status();
  EXPECT_EQ(capped->level, top);
  params.reach_bound = 0.5;
  auto wide = CoarseStarts(h, params, 0, kCoarseStarts);
  ASSERT_TRUE(wide.ok()) << wide.status();
  EXPECT_EQ(wide->level, top);

  // A run from a finer start climbs from that level down.
  params.reach_bound = 0.133;
  auto run = SolveMultilevel(h, params, {.init = InitMethod::kCoarseBest});
  ASSERT_TRUE(run.ok()) << run.status();
  EXPECT_EQ(run->start_level, fine->level);
  EXPECT_EQ(run->initial_top, fine->grasps.front());
  EXPECT_EQ(static_cast<int>(run->levels.size()), fine->level + 1);
  EXPECT_TRUE(run->final_grasp.reachable);
  SolveOptions beyond;
  beyond.start_level = h.num_levels();
  EXPECT_EQ(SolveMultilevelFrom(h, params, fine->grasps.front(), beyond).status().code(),
            absl::StatusCode::kInvalidArgument);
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
