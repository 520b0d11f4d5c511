// Anytime planning within a budget (budget_planner.h).
#include "core/search/budget_planner.h"

#include <algorithm>
#include <limits>
#include <map>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/search/search_test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::BundledHierarchy;
using ::testing::HasSubstr;

// A plan of spot at r = 0.133 within an evaluation budget, on two workers.
absl::StatusOr<BudgetResult> PlanSpotOnTwoWorkers(uint64_t seed, int64_t evaluations) {
  SolverParameters params;
  params.reach_bound = 0.133;
  ThreadExecutor threads(2);
  return PlanWithinBudget(BundledHierarchy("spot.obj"), params,
                          {.seed = seed, .budget = {.evaluations = evaluations}, .workers = 2},
                          threads);
}

// An evaluation budget's answer does not depend on the workers: `plan` again on one.
void ExpectTheSameAnswerOnOneWorker(const MeshHierarchy& h, const SolverParameters& params,
                                    BudgetOptions options, const BudgetResult& plan) {
  InlineExecutor inline_executor;
  options.workers = 1;
  auto again = PlanWithinBudget(h, params, options, inline_executor);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->runs.best().final_grasp.faces, plan.runs.best().final_grasp.faces);
  EXPECT_EQ(again->evaluations, plan.evaluations);
}

// Same seed and evaluation budget: the same answer whatever the number of workers.
TEST(BudgetPlanner, AnEvaluationBudgetIsReproducibleOnAnyNumberOfWorkers) {
  const MeshHierarchy& h = BundledHierarchy("homer.obj");
  SolverParameters params;
  params.reach_bound = 0.133;
  const BudgetOptions options{.seed = 9, .budget = {.evaluations = 6000}, .workers = 1};
  InlineExecutor inline_executor;
  auto one = PlanWithinBudget(h, params, options, inline_executor);
  ThreadExecutor threads(2);
  BudgetOptions two_workers = options;
  two_workers.workers = 2;
  auto two = PlanWithinBudget(h, params, two_workers, threads);
  auto again = PlanWithinBudget(h, params, two_workers, threads);
  ASSERT_TRUE(one.ok() && two.ok() && again.ok());
  for (const BudgetResult* r : {&*two, &*again}) {
    EXPECT_EQ(r->runs.best().final_grasp.faces, one->runs.best().final_grasp.faces);
    EXPECT_EQ(r->runs.best().final_grasp.theta, one->runs.best().final_grasp.theta);
    EXPECT_EQ(r->evaluations, one->evaluations);
    EXPECT_EQ(r->coarse_evaluations, one->coarse_evaluations);
    ASSERT_EQ(r->runs.runs.size(), one->runs.runs.size());
    for (size_t i = 0; i < r->runs.runs.size(); ++i) {
      EXPECT_EQ(r->runs.runs[i].run, static_cast<int>(i));  // a prefix of the run order
      EXPECT_EQ(r->runs.runs[i].final_grasp.faces, one->runs.runs[i].final_grasp.faces);
    }
  }
  EXPECT_GE(one->evaluations, 6000);
  // The counted prefix stops at the first run that reaches the budget.
  EXPECT_LT(one->evaluations - one->runs.runs.back().counters.full_evaluations, 6000);
}

TEST(BudgetPlanner, BestUpdatesOnlyImproveAndTheLastIsTheAnswer) {
  for (const char* mesh : {"stanford-bunny.obj", "fandisk.obj", "spot.obj", "homer.obj"}) {
    const MeshHierarchy& h = BundledHierarchy(mesh);
    SolverParameters params;
    params.reach_bound = 0.133;
    std::vector<BestUpdate> updates;
    std::map<int, std::vector<LevelReport>> levels;  // by run, as reported
    ThreadExecutor threads(2);
    auto plan = PlanWithinBudget(
        h, params, {.seed = 4, .budget = {.evaluations = 8000}, .workers = 2}, threads,
        [&](const LevelReport& l) { levels[l.run].push_back(l); },
        [&](const BestUpdate& b) { updates.push_back(b); });
    ASSERT_TRUE(plan.ok()) << mesh << ": " << plan.status();
    ASSERT_FALSE(updates.empty());
    for (size_t i = 1; i < updates.size(); ++i) {
      EXPECT_TRUE(BetterAnswer(updates[i].grasp, updates[i - 1].grasp, params)) << mesh;
      EXPECT_GE(updates[i].evaluations, updates[i - 1].evaluations) << mesh;
    }
    const GraspReport& answer = plan->runs.best().final_grasp;
    EXPECT_EQ(updates.back().grasp.faces, answer.faces) << mesh;
    EXPECT_EQ(updates.back().run, plan->runs.best().run) << mesh;
    // Exactly the counted runs' levels were reported, once each.
    ASSERT_EQ(levels.size(), plan->runs.runs.size()) << mesh;
    for (const RunResult& run : plan->runs.runs) {
      EXPECT_FALSE(BetterAnswer(run.final_grasp, answer, params)) << mesh << " run " << run.run;
      ASSERT_EQ(levels[run.run].size(), run.levels.size()) << mesh << " run " << run.run;
      EXPECT_EQ(levels[run.run].back().grasp.faces, run.levels.back().grasp.faces) << mesh;
    }
    // Strict reachability: on these meshes a reachable grasp is always found.
    EXPECT_TRUE(answer.reachable) << mesh;
    EXPECT_LE(answer.reachability, params.reach_bound) << mesh;
    // The starts: coarse search first, then random; one polish of the best.
    EXPECT_EQ(plan->runs.runs.front().start, InitMethod::kCoarseBest) << mesh;
    EXPECT_EQ(std::count_if(plan->runs.runs.begin(), plan->runs.runs.end(),
                            [](const RunResult& r) { return r.start == InitMethod::kPolish; }),
              1)
        << mesh;
  }
}

// The run in place k of the run order (no given start here), if random, starts on the level
// below the top if k is odd, else on the top and levels top - 2 .. 1 in turn (the coarse
// search's places and the polish count too), and climbs from there down.
TEST(BudgetPlanner, RandomStartsTakeTheLevelBelowTheTopHalfTheTimeAndTheOthersInTurn) {
  const int top = BundledHierarchy("spot.obj").num_levels() - 1;
  auto plan = PlanSpotOnTwoWorkers(/*seed=*/3, /*evaluations=*/25'000);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_GE(top, 3);
  const auto expected_level = [top](int k) {
    if (k % 2 == 1) return top - 1;
    const int j = (k / 2) % (top - 1);
    return j == 0 ? top : top - 1 - j;
  };
  std::map<int, int> runs_per_level;
  int k = 0;
  for (const RunResult& run : plan->runs.runs) {
    if (run.start != InitMethod::kRandom) continue;
    const int level = expected_level(run.run);
    ++runs_per_level[level];
    ASSERT_FALSE(run.levels.empty()) << "run " << run.run;
    EXPECT_EQ(run.levels.front().level, level) << "run " << run.run;
    EXPECT_EQ(static_cast<int>(run.levels.size()), level + 1) << "run " << run.run;
    EXPECT_EQ(run.levels.back().level, 0) << "run " << run.run;
    ++k;
  }
  EXPECT_GE(k, 2 * top) << "the budget bought too few random runs to see every level twice";
  for (int level = 1; level <= top; ++level) EXPECT_GE(runs_per_level[level], 1) << level;
  EXPECT_GE(2 * runs_per_level[top - 1] + 2, k);  // about half of them
}

// The coarse search has kCoarseStarts fixed places in the run order (it runs on one worker
// while the others start random runs); the places it leaves empty get random starts, so the run
// order stays dense and its answer the same on any number of workers.
TEST(BudgetPlanner, TheCoarseSearchsPlacesAreFixedAndFilledWithRandomStartsIfEmpty) {
  auto plan = PlanSpotOnTwoWorkers(/*seed=*/5, /*evaluations=*/12'000);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_GT(plan->runs.runs.size(), static_cast<size_t>(kCoarseStarts));
  EXPECT_GT(plan->coarse_evaluations, 0);
  for (int i = 0; i < kCoarseStarts; ++i) {
    EXPECT_EQ(plan->runs.runs[i].start, InitMethod::kCoarseBest) << i;
  }
  EXPECT_EQ(plan->runs.runs[kCoarseStarts].start, InitMethod::kRandom);

  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  ThreadExecutor threads(2);
  // Four contacts at r = 0.5: C(100, 4) = 3.9 million tuples of the top level may be reachable,
  // more than the coarse search lists, so it finds nothing and its places are random starts.
  params.contacts = 4;
  params.reach_bound = 0.5;
  const BudgetOptions four{.seed = 5, .budget = {.evaluations = 4000}, .workers = 2};
  auto random_only = PlanWithinBudget(h, params, four, threads);
  ASSERT_TRUE(random_only.ok()) << random_only.status();
  EXPECT_EQ(random_only->coarse_evaluations, 0);
  ASSERT_FALSE(random_only->runs.runs.empty());
  for (size_t i = 0; i < random_only->runs.runs.size(); ++i) {
    const RunResult& run = random_only->runs.runs[i];
    EXPECT_EQ(run.run, static_cast<int>(i));
    if (run.start != InitMethod::kPolish) {
      EXPECT_EQ(run.start, InitMethod::kRandom) << i;
    }
  }
  ExpectTheSameAnswerOnOneWorker(h, params, four, *random_only);
}

// The polish climbs level 0 from the best run's answer: the full product with eta + 1, moves of
// one contact over wider neighbourhoods, then the full product with eta + 2, each from where
// the last ended. On the bunny at r = 0.5 a one-contact move finds what the full products do
// not (0.2883 -> 0.2889), and the answer is the same on one worker.
TEST(BudgetPlanner, ThePolishMovesOneContactAtATimeOverWiderNeighbourhoods) {
  const MeshHierarchy& h = BundledHierarchy("stanford-bunny.obj");
  SolverParameters params;
  params.reach_bound = 0.5;
  const BudgetOptions options{.seed = 0, .budget = {.evaluations = 25'000}, .workers = 2};
  ThreadExecutor threads(2);
  auto plan = PlanWithinBudget(h, params, options, threads);
  ASSERT_TRUE(plan.ok()) << plan.status();
  const auto polish =
      std::find_if(plan->runs.runs.begin(), plan->runs.runs.end(),
                   [](const RunResult& r) { return r.start == InitMethod::kPolish; });
  ASSERT_NE(polish, plan->runs.runs.end());
  // More climbs than the two full products, every one on level 0, none ending lower.
  ASSERT_GT(polish->levels.size(), 2u);
  bool improved_after_the_first = false;
  for (size_t i = 0; i < polish->levels.size(); ++i) {
    EXPECT_EQ(polish->levels[i].level, 0) << i;
    if (i == 0) continue;
    EXPECT_GE(polish->levels[i].grasp.theta, polish->levels[i - 1].grasp.theta) << i;
    // Climb 0 is the full product with eta 2; the full products with eta 2 and 3 alone end at
    // 0.2883 here, so an improvement after it is a one-contact move's.
    if (polish->levels[i].grasp.theta > polish->levels[i - 1].grasp.theta) {
      improved_after_the_first = true;
    }
  }
  EXPECT_TRUE(improved_after_the_first);
  double best_run_theta = -std::numeric_limits<double>::infinity();
  for (const RunResult& run : plan->runs.runs) {
    if (run.start != InitMethod::kPolish && run.run < polish->run) {
      best_run_theta = std::max(best_run_theta, run.final_grasp.theta);
    }
  }
  EXPECT_GT(polish->final_grasp.theta, best_run_theta);
  EXPECT_TRUE(polish->final_grasp.reachable);
  EXPECT_LE(polish->final_grasp.reachability, params.reach_bound);

  ExpectTheSameAnswerOnOneWorker(h, params, options, *plan);
}

TEST(BudgetPlanner, ATimeBudgetEndsWithAnAnswerAndTheCallersStopWithAnError) {
  const MeshHierarchy& h = BundledHierarchy("stanford-bunny.obj");
  SolverParameters params;
  ThreadExecutor threads(2);
  auto timed =
      PlanWithinBudget(h, params, {.seed = 1, .budget = {.seconds = 0.2}, .workers = 2}, threads);
  ASSERT_TRUE(timed.ok()) << timed.status();
  EXPECT_FALSE(timed->runs.runs.empty());
  EXPECT_GT(timed->runs.best().final_grasp.q, 0.0);
  // Generous: the budget ends the search, the machine may be slow (no timing assertion).
  EXPECT_LT(timed->seconds, 20.0);

  StopToken stop;
  stop.RequestStop();
  auto stopped = PlanWithinBudget(
      h, params, {.seed = 1, .budget = {.seconds = 5}, .workers = 2, .stop = &stop}, threads);
  EXPECT_EQ(stopped.status().code(), absl::StatusCode::kCancelled);
}

TEST(BudgetPlanner, AGivenStartIsTheFirstRun) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  InlineExecutor executor;
  auto plan = PlanWithinBudget(
      h, params, {.seed = 2, .budget = {.evaluations = 1}, .initial_faces = {10, 200, 3000}},
      executor);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->runs.runs.size(), 1u);  // the budget is spent by the coarse search and run 0
  EXPECT_EQ(plan->runs.runs[0].start, InitMethod::kGiven);
}

TEST(BudgetPlanner, BadBudgetsAndStartsAreInvalidArguments) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  InlineExecutor executor;
  for (const PlanBudget& bad : {PlanBudget{}, PlanBudget{.seconds = -1}, PlanBudget{.seconds = 1e9},
                                PlanBudget{.evaluations = -5}}) {
    auto plan = PlanWithinBudget(h, params, {.budget = bad}, executor);
    EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
  }
  EXPECT_TRUE(CheckBudgetStarts(InitMethod::kRandom, 1).ok());
  EXPECT_TRUE(CheckBudgetStarts(InitMethod::kGiven, 1).ok());
  EXPECT_TRUE(CheckBudgetStarts(InitMethod::kCoarseBest, 1).ok());
  EXPECT_EQ(CheckBudgetStarts(InitMethod::kKMeans, 1).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(CheckBudgetStarts(InitMethod::kRandom, 4).message()),
              HasSubstr("restarts"));
}

}  // namespace
}  // namespace graspd
