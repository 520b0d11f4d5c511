// Refinement on one level (Sec. IV-C, Alg. 2): greedy hill climbing over the Cartesian product
// of the contacts' eta-order neighbourhoods (Eq. 4), optionally adaptive. For many contacts the
// product grows as |N|^m; SolverParameters::max_moved_contacts then limits a step to grasps
// that move at most that many contacts (MovedContactsPerStep).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/stop_token.h"
#include "core/search/level_objective.h"
#include "core/search/solver_reports.h"

namespace graspd {

struct HillClimbResult {
  GraspFaces grasp;
  ObjectiveValue value;
  // Neighbourhood scans (the "steps" of Alg. 2, including the final scan that found no
  // improvement) and accepted moves (= steps - 1 unless stopped or capped).
  int steps = 0;
  int moves = 0;
  // The grasp before the first scan and after every move, and its theta: path.size() = moves+1.
  std::vector<GraspFaces> path;
  std::vector<double> path_theta;
  bool stopped = false;  // the stop token fired; `grasp` is the best found so far
};

struct HillClimbOptions {
  // Checked before every scan and, within one, every 2^15 candidates bounded and 64 evaluated.
  // A scan cut short ends the climb on the best grasp it found that is strictly better than
  // the one it started from (a move), or on that one.
  const StopToken* stop = nullptr;
  // Of `objective`'s counter, checked before every scan and before every exact evaluation, so
  // a climb never evaluates past it, and one cut by it is reproducible (a scan's evaluations
  // come in a fixed order).
  int64_t max_full_evaluations = std::numeric_limits<int64_t>::max();
  // The level the answer is read from: the schedule's final polish may run (MoveSchedule).
  bool final_level = false;
};

// Climbs from `start` (distinct usable faces of objective's level) until no grasp of the
// step's neighbourhood (the full product, or moves of at most max_moved_contacts contacts) has a
// strictly larger theta (ties keep the current grasp). Candidates that a support-function bound
// proves cannot win are skipped without computing Q: the result is the same as evaluating every
// candidate. InvalidArgument if a step's neighbourhood has more grasps than
// params.max_candidates_per_step (the parameters ask for too much work).
absl::StatusOr<HillClimbResult> HillClimb(LevelObjective& objective, const GraspFaces& start,
                                          const HillClimbOptions& options = {});

}  // namespace graspd
