// What the solver reports: a grasp, a refined level, a run. Plain values (no hierarchy, no
// quality code), so that the clients and the proto conversions can hold and convert results
// without the solver.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/strings/string_view.h"
#include "core/common/eigen_types.h"

namespace graspd {

using GraspFaces = std::vector<int32_t>;  // one face per contact, contact order kept

// Counters every search reports.
struct EvaluationCounters {
  int64_t full_evaluations = 0;  // exact Q computations (the expensive part)
  int64_t lut_hits = 0;          // grasps found in the look-up table
  int64_t bounded = 0;           // grasps settled by a support-function bound alone
  EvaluationCounters& operator+=(const EvaluationCounters& o) {
    full_evaluations += o.full_evaluations;
    lut_hits += o.lut_hits;
    bounded += o.bounded;
    return *this;
  }
};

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

// A budget's new best answer (budget_planner.h), sent as soon as it is known (in run order under an
// evaluation budget). Successive updates are strictly better (BetterAnswer).
struct BestUpdate {
  int run = 0;
  InitMethod start = InitMethod::kRandom;
  GraspReport grasp;             // on level 0
  double elapsed_seconds = 0.0;  // since the call started
  int64_t evaluations = 0;       // counted toward the budget so far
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

}  // namespace graspd
