// ReachMode: STRICT returns the best reachable grasp evaluated on level 0, PAPER the climb's end.
#include <algorithm>
#include <limits>

#include "core/quality/objective.h"
#include "core/search/initialization.h"
#include "core/search/multilevel_solver.h"
#include "core/search/restarts.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/search/search_test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::BundledHierarchy;
using ::testing::HasSubstr;

// Q, R and theta of a level-0 grasp recomputed from scratch (not through the solver's tables).
GraspMetrics Recompute(const MeshHierarchy& h, const GraspFaces& faces,
                       const SolverParameters& params) {
  GraspFaces sorted = faces;
  std::sort(sorted.begin(), sorted.end());
  std::vector<Vec3> contacts, normals;
  for (int32_t f : sorted) {
    contacts.push_back(h.level(0).contacts.midpoint(f));
    normals.push_back(h.level(0).contacts.inward_normal(f));
  }
  return EvaluateGraspMetrics(contacts, normals, params.friction, params.reach_bound, params.alpha);
}

TEST(LevelObjective, BestReachableIsTheHighestThetaAmongEvaluatedGraspsWithinTheBound) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  params.reach_bound = 0.2;
  QualityEvaluator evaluator;
  LevelObjective objective(h.level(1).contacts, params, &evaluator);
  EXPECT_FALSE(objective.best_reachable().has_value());
  SeededRandom random(17);
  double best = -std::numeric_limits<double>::infinity();
  int reachable = 0;
  for (int i = 0; i < 400; ++i) {
    const GraspFaces g = *RandomGrasp(h.level(1).contacts, 3, random);
    const ObjectiveValue v = objective.Evaluate(g);
    if (v.reachability <= params.reach_bound) {
      ++reachable;
      best = std::max(best, v.theta);
    }
  }
  ASSERT_GT(reachable, 0) << "the bound is too small for this test";
  ASSERT_LT(reachable, 400) << "the bound is too large for this test";
  ASSERT_TRUE(objective.best_reachable().has_value());
  EXPECT_EQ(objective.best_reachable()->value.theta, best);
  EXPECT_LE(objective.best_reachable()->value.reachability, params.reach_bound);
  // The faces it names evaluate to the value it holds.
  EXPECT_EQ(objective.Evaluate(objective.best_reachable()->Faces()).theta, best);
}

// Property: over many seeds, meshes and bounds, a STRICT run's final grasp is reachable whenever
// any grasp its level-0 climb visited was, and it is at least as good as every one of them; it is
// the PAPER run's final grasp whenever that is reachable; its numbers are the grasp's own.
TEST(ReachMode, StrictNeverReturnsAnUnreachableGraspWhenAReachableOneWasEvaluated) {
  int unreachable_paper_ends = 0;
  int rescued = 0;
  for (const char* mesh : {"stanford-bunny.obj", "fandisk.obj", "spot.obj", "homer.obj"}) {
    const MeshHierarchy& h = BundledHierarchy(mesh);
    for (double r : {0.05, 0.133, 0.5}) {
      for (uint64_t seed = 0; seed < 4; ++seed) {
        SolverParameters strict;
        strict.reach_bound = r;
        SolverParameters paper = strict;
        paper.reach_mode = ReachMode::kPaper;
        auto s = SolveMultilevel(h, strict, {.seed = seed});
        auto p = SolveMultilevel(h, paper, {.seed = seed});
        ASSERT_TRUE(s.ok() && p.ok()) << mesh;
        const std::string where = absl::StrCat(mesh, " r=", r, " seed=", seed);
        // The climb is the same in both modes: only the answer differs.
        ASSERT_EQ(s->levels.back().grasp.faces, p->levels.back().grasp.faces) << where;
        EXPECT_EQ(p->final_grasp.faces, p->levels.back().grasp.faces) << where;
        const GraspReport& answer = s->final_grasp;
        const GraspMetrics own = Recompute(h, answer.faces, strict);
        EXPECT_NEAR(own.q, answer.q, 1e-12) << where;
        EXPECT_EQ(own.reachability, answer.reachability) << where;
        EXPECT_EQ(answer.reachable, answer.reachability <= r) << where;
        EXPECT_EQ(p->final_grasp.reachable, p->final_grasp.reachability <= r) << where;
        if (p->final_grasp.reachable) {
          EXPECT_EQ(answer.faces, p->final_grasp.faces) << where;
          continue;
        }
        ++unreachable_paper_ends;
        for (const GraspFaces& visited : s->levels.back().path) {
          const GraspMetrics v = Recompute(h, visited, strict);
          if (v.reachability > r) continue;
          EXPECT_TRUE(answer.reachable) << where;
          EXPECT_GE(answer.theta, v.theta - 1e-12) << where;
        }
        rescued += answer.reachable;
      }
    }
  }
  // The sweep must exercise the interesting case: climbs that end unreachable, some rescued.
  EXPECT_GT(unreachable_paper_ends, 0);
  EXPECT_GT(rescued, 0);
}

TEST(ReachMode, StrictRestartsPreferAReachableRunAndWarnOnlyWhenThereIsNone) {
  const MeshHierarchy& h = BundledHierarchy("stanford-bunny.obj");
  SolverParameters params;
  params.reach_bound = 0.133;
  InlineExecutor executor;
  auto result = RunRestarts(h, params, {.seed = 3, .restarts = 8}, executor);
  ASSERT_TRUE(result.ok());
  const GraspReport& best = result->best().final_grasp;
  for (const RunResult& run : result->runs) {
    if (run.final_grasp.reachable) {
      EXPECT_TRUE(best.reachable);
      EXPECT_GE(best.theta, run.final_grasp.theta);
    }
  }
  EXPECT_EQ(AnswerWarning(*result, params).empty(), best.reachable);

  // A bound no grasp of three distinct faces can meet: the answer says so.
  params.reach_bound = 1e-6;
  auto none = RunRestarts(h, params, {.seed = 3, .restarts = 2}, executor);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->best().final_grasp.reachable);
  EXPECT_THAT(AnswerWarning(*none, params), HasSubstr("no reachable grasp"));
  params.reach_mode = ReachMode::kPaper;
  EXPECT_EQ(AnswerWarning(*none, params), "");
}

}  // namespace
}  // namespace graspd
