// N independent multilevel runs (random restarts, or every k-means start) and the best of them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/search/executor.h"
#include "core/search/multilevel_solver.h"

namespace graspd {

struct RestartOptions {
  InitMethod init = InitMethod::kRandom;
  uint64_t seed = 0;  // run i uses RestartSeed(seed, i)
  // random: this many runs; k-means and coarse: one run per start; given: 1 run.
  int restarts = 1;
  GraspFaces initial_faces;  // kGiven: faces of level 0
  const StopToken* stop = nullptr;
};

struct RestartsResult {
  std::vector<RunResult> runs;  // in run order (RunResult::run is the run's index)
  int skipped_runs = 0;         // runs not started because the stop token had fired
  int best_run = 0;             // BetterAnswer over the final grasps, lowest index on ties
  const RunResult& best() const { return runs[best_run]; }
};

// Runs on `executor`. `on_level` may be called concurrently from several runs (it must be
// thread-safe); each report carries its run index. InvalidArgument for restarts outside
// 1..10,000, otherwise the errors of SolveMultilevel (the first run's error wins). Once the
// stop token fires, runs that have not started are skipped (skipped_runs); Cancelled if none ran.
absl::StatusOr<RestartsResult> RunRestarts(const MeshHierarchy& hierarchy,
                                           const SolverParameters& params,
                                           const RestartOptions& options, Executor& executor,
                                           const LevelCallback& on_level = nullptr);

// Empty, or in words what the caller must know about the answer: under ReachMode::kStrict, that
// no run evaluated a reachable grasp, so the best is unreachable, and what to change.
std::string AnswerWarning(const RestartsResult& result, const SolverParameters& params);

}  // namespace graspd
