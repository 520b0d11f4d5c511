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

namespace graspd {

// kCoarseBest: a best grasp of the top level per k-means cluster combination (coarse_search.h).
// kPolish: not an initialisation but a budget's refinement of its best answer on level 0 with
// larger neighbourhoods (budget_planner.h); it only appears in results.
enum class InitMethod { kRandom, kKMeans, kGiven, kCoarseBest, kPolish };

// "random", "kmeans", "given", "coarse", "polish": the names graspctl and the logs use.
absl::string_view InitMethodName(InitMethod method);

// A grasp with everything a caller needs, in both frames.
struct GraspReport {
  int level = 0;
  GraspFaces faces;              // face indices of `level`
  std::vector<Vec3> contacts_N;  // midpoints, level 0's normalised frame
  std::vector<Vec3> contacts_O;  // the same points in the caller's frame
  std::vector<Vec3> normals;     // inward unit normals (identical in both frames)
  double q = 0.0;
  double reachability = 0.0;  // normalised units
  double theta = 0.0;
  bool force_closed = false;
  bool reachable = false;  // reachability <= r
};

// Sent through the callback after every level is refined.
struct LevelReport {
  int run = 0;    // restart index
  int level = 0;  // 0 = input mesh
  int num_levels = 0;
  int level_faces = 0;
  GraspReport grasp;
  int steps = 0;                      // hill-climbing scans on this level (Alg. 2 iterations)
  int moves = 0;                      // accepted moves on this level
  std::vector<GraspFaces> path;       // grasp on this level before refinement and after each move
  EvaluationCounters level_counters;  // this level only
  EvaluationCounters counters;        // cumulative over the run
  double elapsed_seconds = 0.0;       // since the run started
};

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

struct RunResult {
  int run = 0;
  uint64_t seed = 0;
  InitMethod start = InitMethod::kRandom;  // where the initial grasp came from
  GraspFaces initial_top;                  // the initial grasp, on level start_level
  int start_level = 0;                     // the first level climbed (the top level mostly)
  std::vector<LevelReport> levels;         // top level first, level 0 last
  // On level 0. ReachMode::kPaper: the climb's end. kStrict: the climb's end if it is
  // reachable, else the best reachable grasp settled on level 0, else the best reachable grasp
  // of a second level-0 climb under a steep penalty (kReachRepairAlpha); final_grasp.reachable
  // is false only when neither found one.
  GraspReport final_grasp;
  EvaluationCounters counters;
  double seconds = 0.0;
  bool stopped = false;  // the stop token fired: final_grasp is the best so far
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
