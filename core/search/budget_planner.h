// Anytime planning within a budget: multilevel runs from diverse starts until a wall-time or
// exact-evaluation budget is spent, keeping the best answer found.
//
//   BudgetOptions options{.seed = 1, .budget = {.seconds = 0.25}, .workers = 2};
//   auto plan = PlanWithinBudget(hierarchy, params, options, executor, nullptr,
//                                [](const BestUpdate& b) { std::cout << b.grasp.q << "\n"; });
//
// Starts, in run order: the caller's faces (if given), then kCoarseStarts places for a coarse
// level's best grasps per k-means cluster combination (CoarseStarts: the top level, or at small
// r a finer one, searched exhaustively; the finer the level, the larger the budget must be),
// then seeded random grasps (run i from RestartSeed(seed, i)), as many as the budget buys, drawn
// on the levels above level 0 (the run k places after the given start: on level top - 1 if k is
// odd, else on top, top - 2, ..., 1 in turn by k / 2) and refined down from there. The coarse
// search runs on one worker while the others start random runs; a coarse place it leaves empty gets
// a random start.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/stop_token.h"
#include "core/search/coarse_search.h"
#include "core/search/executor.h"
#include "core/search/multilevel_solver.h"
#include "core/search/restarts.h"

namespace graspd {

struct PlanBudget {
  // Wall time from the call's start; the runs still going then stop and their best so far
  // counts, but the first run always completes (a tiny budget still buys one whole run).
  // 0 = no time limit. Seconds, 0..3600.
  double seconds = 0.0;
  // Exact Q evaluations over the coarse search and all runs. Runs are counted in run order and
  // complete once started, so the answer depends only on (seed, evaluations) whatever the
  // number of workers: the counted runs are the shortest prefix of the run order whose
  // evaluations reach the budget (the coarse search's count with its first place's run).
  // 0 = no limit. Count, 0..10^9.
  int64_t evaluations = 0;

  bool active() const { return seconds > 0 || evaluations > 0; }
};

// InvalidArgument naming the field and its range; OK for an inactive budget.
absl::Status ValidatePlanBudget(const PlanBudget& budget);

// A budget chooses its own starts and number of runs: InvalidArgument unless `init` is random,
// coarse (both mean the budget's own starts) or given, and `restarts` is 1.
absl::Status CheckBudgetStarts(InitMethod init, int restarts);

struct BudgetOptions {
  uint64_t seed = 0;
  PlanBudget budget;         // must be active
  GraspFaces initial_faces;  // optional: faces of level 0, the first run's start
  int workers = 1;           // runs at once on the executor
  // A caller's cancellation or deadline: it ends the call with an error, where the budget ends
  // it with an answer.
  const StopToken* stop = nullptr;
};

// BestUpdate (a new best answer, in solver_reports.h) as each is known.
using BestCallback = std::function<void(const BestUpdate&)>;

struct BudgetResult {
  RestartsResult runs;             // the counted runs, in run order; best() is the answer
  int64_t evaluations = 0;         // counted: the coarse search plus the counted runs
  int64_t coarse_evaluations = 0;  // of which the coarse search
  int discarded_runs = 0;  // finished past an evaluation budget (or its runs share), not counted
  double seconds = 0.0;
};

// InvalidArgument for bad parameters, budget or initial faces; Cancelled / the stop's error
// when options.stop fires (DeadlineExceeded is the caller's to report); otherwise the first
// failing run's error. `on_level` gets every counted run's per-level reports when the run is
// counted, just before the best update it may cause; both callbacks are serialised and may be
// null.
absl::StatusOr<BudgetResult> PlanWithinBudget(const MeshHierarchy& hierarchy,
                                              const SolverParameters& params,
                                              const BudgetOptions& options, Executor& executor,
                                              const LevelCallback& on_level = nullptr,
                                              const BestCallback& on_best = nullptr);

}  // namespace graspd
