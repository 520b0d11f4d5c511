// The multilevel refinement driver (Alg. 1): initialise on the top level, refine by hill
// climbing, extend to the level below by face matching (Eq. 5), refine again, down to level 0.
//
//   SolveOptions options;              // random initialisation, seed 0
//   auto run = SolveMultilevel(hierarchy, params, options, [](const LevelReport& r) {
//     std::cout << r.level << " " << r.grasp.theta << "\n";
//   });
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/common/stop_token.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/search/hill_climbing.h"
#include "core/search/level_objective.h"
#include "core/search/solver_parameters.h"
#include "core/search/solver_reports.h"

namespace graspd {

using LevelCallback = std::function<void(const LevelReport&)>;

struct SolveOptions {
  InitMethod init = InitMethod::kRandom;
  uint64_t seed = 0;
  GraspFaces initial_faces;  // kGiven: faces of level 0 (the input mesh)
  int run = 0;               // copied into reports
  // SolveMultilevelFrom: the level its initial faces are on (they are climbed there first);
  // -1 = the top level.
  int start_level = -1;
  const StopToken* stop = nullptr;
};

// One run from one initial grasp. InvalidArgument for bad parameters or initial faces,
// FailedPrecondition if the top level has fewer usable faces than contacts, ResourceExhausted
// (see HillClimb). With kKMeans, the run starts from the best of the heuristic's starts; use
// RunRestarts for all of them. A fired stop token is not an error: `stopped` says so.
absl::StatusOr<RunResult> SolveMultilevel(const MeshHierarchy& hierarchy,
                                          const SolverParameters& params,
                                          const SolveOptions& options,
                                          const LevelCallback& on_level = nullptr);

// Same, starting from a given grasp on level options.start_level (the top level by default; used
// by restarts, k-means and coarse starts). InvalidArgument for a start level the hierarchy does
// not have.
absl::StatusOr<RunResult> SolveMultilevelFrom(const MeshHierarchy& hierarchy,
                                              const SolverParameters& params,
                                              const GraspFaces& initial_top,
                                              const SolveOptions& options,
                                              const LevelCallback& on_level = nullptr);

namespace internal {
// SolveMultilevelFrom for `params` that already passed ValidateSolverParameters: callers that
// run many solves on one set of parameters (RunRestarts, PlanWithinBudget) check them once.
absl::StatusOr<RunResult> SolveMultilevelFromValidated(const MeshHierarchy& hierarchy,
                                                       const SolverParameters& params,
                                                       const GraspFaces& initial_top,
                                                       const SolveOptions& options,
                                                       const LevelCallback& on_level = nullptr);
}  // namespace internal

// A grasp of `level` with its metrics, contacts mapped to the caller's frame; reachable iff
// value.reachability <= reach_bound.
GraspReport MakeGraspReport(const MeshHierarchy& hierarchy, int level, const GraspFaces& faces,
                            const ObjectiveValue& value, double reach_bound);

// The report of one refined level: the climb's end and path, `objective`'s counters for the level
// and `counters` for the run so far.
LevelReport MakeLevelReport(const MeshHierarchy& hierarchy, const SolverParameters& params, int run,
                            int level, HillClimbResult climb,
                            const EvaluationCounters& level_counters,
                            const EvaluationCounters& counters, double elapsed_seconds);

// ReachMode::kStrict: when the level-0 climb ends beyond r with no reachable candidate evaluated,
// a second level-0 climb from its end with alpha = max(alpha, this) looks for a reachable grasp.
inline constexpr double kReachRepairAlpha = 100.0;

// The grasp a run returns on level 0 given the climb's end there (see RunResult::final_grasp).
GraspReport ChooseFinalGrasp(const MeshHierarchy& hierarchy, const SolverParameters& params,
                             const LevelObjective& level0, const GraspFaces& climb_end,
                             const ObjectiveValue& climb_value);

// Whether grasp a beats grasp b as a plan's answer: higher theta, and under ReachMode::kStrict
// a reachable grasp before any unreachable one.
bool BetterAnswer(const GraspReport& a, const GraspReport& b, const SolverParameters& params);

}  // namespace graspd
