// Refinement on one level (Sec. IV-C, Alg. 2): greedy hill climbing over the Cartesian product
// of the contacts' eta-order neighbourhoods (Eq. 4), optionally adaptive.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/stop_token.h"
#include "core/search/level_objective.h"

namespace graspd {

using GraspFaces = std::vector<int32_t>;  // one face per contact, contact order kept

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

// Climbs from `start` (distinct usable faces of objective's level) until no grasp of the
// neighbourhood has a strictly larger theta (ties keep the current grasp). Candidates that a
// support-function bound proves cannot win are skipped without computing Q: the result is the
// same as evaluating every candidate. Checks `stop` before every scan and every 2^20
// candidates. ResourceExhausted if a neighbourhood product exceeds
// params.max_candidates_per_step.
absl::StatusOr<HillClimbResult> HillClimb(LevelObjective& objective, const GraspFaces& start,
                                          const StopToken* stop = nullptr);

}  // namespace graspd
