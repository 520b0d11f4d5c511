// The multilevel driver (Alg. 1), its initialisations and restarts.
#include "core/search/multilevel_solver.h"

#include <set>

#include "core/search/initialization.h"
#include "core/search/kmeans.h"
#include "core/search/restarts.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/search/search_test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::BundledHierarchy;
using ::testing::HasSubstr;

TEST(MultilevelSolver, ReportsEveryLevelTopDownEndingOnTheInputMesh) {
  const MeshHierarchy& h = BundledHierarchy("stanford-bunny.obj");
  SolverParameters params;
  params.reach_bound = 0.133;
  std::vector<LevelReport> seen;
  auto run =
      SolveMultilevel(h, params, {.seed = 11}, [&](const LevelReport& r) { seen.push_back(r); });
  ASSERT_TRUE(run.ok()) << run.status();
  ASSERT_EQ(static_cast<int>(seen.size()), h.num_levels());
  for (int i = 0; i < h.num_levels(); ++i) {
    const LevelReport& r = seen[i];
    EXPECT_EQ(r.level, h.num_levels() - 1 - i);
    EXPECT_EQ(r.level_faces, h.level(r.level).contacts.num_faces());
    ASSERT_EQ(r.grasp.faces.size(), 3u);
    for (int32_t f : r.grasp.faces) EXPECT_TRUE(h.level(r.level).contacts.usable(f));
    EXPECT_EQ(r.path.front().size(), 3u);
    EXPECT_EQ(r.path.back(), r.grasp.faces);
    if (i > 0) {
      EXPECT_GE(r.counters.full_evaluations, seen[i - 1].counters.full_evaluations);
      EXPECT_GE(r.elapsed_seconds, seen[i - 1].elapsed_seconds);
    }
    for (size_t c = 0; c < 3; ++c) {  // the two frames agree through the hierarchy's frame
      EXPECT_LT((h.frame().ToNormalized(r.grasp.contacts_O[c]) - r.grasp.contacts_N[c]).norm(),
                1e-12);
    }
  }
  EXPECT_EQ(run->final_grasp.faces, seen.back().grasp.faces);
  EXPECT_EQ(run->final_grasp.level, 0);
  EXPECT_GT(run->counters.full_evaluations, 0);
}

TEST(MultilevelSolver, SameSeedSameGraspOtherSeedOtherStart) {
  const MeshHierarchy& h = BundledHierarchy("homer.obj");
  SolverParameters params;
  auto a = SolveMultilevel(h, params, {.seed = 5});
  auto b = SolveMultilevel(h, params, {.seed = 5});
  auto c = SolveMultilevel(h, params, {.seed = 6});
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->final_grasp.faces, b->final_grasp.faces);
  EXPECT_EQ(a->final_grasp.theta, b->final_grasp.theta);
  EXPECT_NE(a->initial_top, c->initial_top);
}

TEST(MultilevelSolver, GivenFacesAreLiftedToTheTopAndValidated) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  auto run =
      SolveMultilevel(h, params, {.init = InitMethod::kGiven, .initial_faces = {10, 2000, 4000}});
  ASSERT_TRUE(run.ok()) << run.status();
  EXPECT_EQ(run->initial_top.size(), 3u);
  for (int32_t f : run->initial_top) EXPECT_LT(f, h.level(h.num_levels() - 1).contacts.num_faces());

  auto out_of_range =
      SolveMultilevel(h, params, {.init = InitMethod::kGiven, .initial_faces = {1, 2, 999999}});
  EXPECT_EQ(out_of_range.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(out_of_range.status().message()), HasSubstr("out of range"));
  auto repeated =
      SolveMultilevel(h, params, {.init = InitMethod::kGiven, .initial_faces = {1, 1, 2}});
  EXPECT_THAT(std::string(repeated.status().message()), HasSubstr("twice"));
  auto wrong_count =
      SolveMultilevel(h, params, {.init = InitMethod::kGiven, .initial_faces = {1, 2}});
  EXPECT_THAT(std::string(wrong_count.status().message()), HasSubstr("contacts = 3"));
}

TEST(MultilevelSolver, PreFiredStopTokenStillReturnsALevelZeroGrasp) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  StopToken stop;
  stop.RequestStop();
  auto run = SolveMultilevel(h, SolverParameters{}, {.seed = 1, .stop = &stop});
  ASSERT_TRUE(run.ok());
  EXPECT_TRUE(run->stopped);
  EXPECT_EQ(run->final_grasp.level, 0);
  EXPECT_EQ(run->final_grasp.faces.size(), 3u);
  EXPECT_EQ(run->levels.size(), 1u);  // the top level reported, then the descent was cut short
}

TEST(MultilevelSolver, RejectsBadParameters) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  params.contacts = 9;
  auto run = SolveMultilevel(h, params, {});
  EXPECT_EQ(run.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(run.status().message()), HasSubstr("contacts"));
}

// The clusters KMeansStarts forms (same keys, same seed), recomputed independently of it.
struct TopLevelClusters {
  TopLevelClusters(const HierarchyLevel& top, uint64_t seed) {
    std::vector<Vec6> keys;
    for (int32_t f = 0; f < top.contacts.num_faces(); ++f) {
      if (!top.contacts.usable(f)) continue;
      faces.push_back(f);
      keys.push_back(MatchingKey(top.contacts, top.matching_frame, f));
    }
    label = KMeansClusters(keys, 6, seed);
  }
  int operator()(int32_t face) const {
    return label[std::lower_bound(faces.begin(), faces.end(), face) - faces.begin()];
  }
  std::vector<int32_t> faces;  // usable faces, ascending
  std::vector<int> label;
};

TEST(KMeansInitialisation, GivesTwentyStartsOneFacePerClusterTriple) {
  const MeshHierarchy& h = BundledHierarchy("stanford-bunny.obj");
  const HierarchyLevel& top = h.level(h.num_levels() - 1);
  SolverParameters params;
  params.reach_bound = 0.33;
  QualityEvaluator evaluator;
  LevelObjective objective(top.contacts, params, &evaluator);
  auto starts = KMeansStarts(top, objective, 42);
  ASSERT_TRUE(starts.ok()) << starts.status();
  EXPECT_EQ(starts->size(), 20u);

  const TopLevelClusters clusters_of(top, 42);
  std::set<std::set<int>> combos;
  for (const GraspFaces& g : *starts) {
    ASSERT_EQ(g.size(), 3u);
    std::set<int> clusters;
    for (int32_t f : g) clusters.insert(clusters_of(f));
    EXPECT_EQ(clusters.size(), 3u);
    combos.insert(clusters);
  }
  EXPECT_EQ(combos.size(), 20u);  // every triple of the 6 clusters once
}

TEST(KMeansInitialisation, StartIsTheBestGraspOfItsClusterTriple) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  const HierarchyLevel& top = h.level(h.num_levels() - 1);
  SolverParameters params;
  QualityEvaluator evaluator;
  LevelObjective objective(top.contacts, params, &evaluator);
  auto starts = KMeansStarts(top, objective, 9);
  ASSERT_TRUE(starts.ok());
  const TopLevelClusters cluster_of(top, 9);
  const std::vector<int32_t>& faces = cluster_of.faces;
  // Exhaustively re-check the first start's triple.
  const GraspFaces& g = starts->front();
  const double theta = objective.Evaluate(g).theta;
  std::vector<std::vector<int32_t>> members(3);
  for (int32_t f : faces) {
    for (int i = 0; i < 3; ++i)
      if (cluster_of(f) == cluster_of(g[i])) members[i].push_back(f);
  }
  for (int32_t a : members[0])
    for (int32_t b : members[1])
      for (int32_t c : members[2]) {
        EXPECT_LE(objective.Evaluate(GraspFaces{a, b, c}).theta, theta);
      }
}

TEST(Restarts, RunsEveryStartAndPicksTheBestInlineOrThreaded) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  RestartOptions options;
  options.seed = 3;
  options.restarts = 4;
  InlineExecutor inline_executor;
  ThreadExecutor threads(2);
  std::atomic<int> reports{0};
  auto a = RunRestarts(h, params, options, inline_executor);
  auto b = RunRestarts(h, params, options, threads, [&](const LevelReport&) { ++reports; });
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->runs.size(), 4u);
  EXPECT_EQ(reports.load(), 4 * h.num_levels());
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(a->runs[i].final_grasp.faces, b->runs[i].final_grasp.faces);
    EXPECT_LE(a->runs[i].final_grasp.theta, a->best().final_grasp.theta);
  }
  EXPECT_EQ(a->best_run, b->best_run);
  // Run 0 is the single run with the same seed.
  auto single = SolveMultilevel(h, params, {.seed = 3});
  EXPECT_EQ(single->final_grasp.faces, a->runs[0].final_grasp.faces);

  options.restarts = 0;
  EXPECT_EQ(RunRestarts(h, params, options, inline_executor).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// The runs of RunRestarts skip the check (it checked once); every public entry point still
// makes it, for embedders that call them directly.
TEST(MultilevelSolver, EveryPublicEntryPointValidatesTheParameters) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters bad;
  bad.contacts = 1;
  const std::string expected(ValidateSolverParameters(bad).message());
  ASSERT_FALSE(expected.empty());
  const auto run = SolveMultilevel(h, bad, {.seed = 1});
  EXPECT_EQ(run.status(), absl::InvalidArgumentError(expected));
  const auto from = SolveMultilevelFrom(h, bad, {0, 1, 2}, {.seed = 1});
  EXPECT_EQ(from.status(), absl::InvalidArgumentError(expected));
  InlineExecutor executor;
  const auto restarts = RunRestarts(h, bad, {.seed = 1, .restarts = 2}, executor);
  EXPECT_EQ(restarts.status(), absl::InvalidArgumentError(expected));
}

TEST(Restarts, StopSkipsRunsThatHaveNotStarted) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  RestartOptions options;
  options.restarts = 200;
  StopToken stop;
  options.stop = &stop;
  InlineExecutor executor;
  auto result = RunRestarts(h, SolverParameters{}, options, executor,
                            [&](const LevelReport&) { stop.RequestStop(); });
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->runs.size(), 1u);  // the first run was cut short, the other 199 skipped
  EXPECT_TRUE(result->runs[0].stopped);
  EXPECT_EQ(result->skipped_runs, 199);

  auto none = RunRestarts(h, SolverParameters{}, options, executor);  // already stopped
  EXPECT_EQ(none.status().code(), absl::StatusCode::kCancelled);
}

TEST(Restarts, KMeansRunsOnePerStart) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  RestartOptions options;
  options.init = InitMethod::kKMeans;
  InlineExecutor executor;
  auto result = RunRestarts(h, SolverParameters{}, options, executor);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->runs.size(), 20u);
}

}  // namespace
}  // namespace graspd
