#include "core/search/solver_parameters.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/common/out_of_range.h"

namespace graspd {

absl::Status ValidateSolverParameters(const SolverParameters& p) {
  if (p.contacts < 2 || p.contacts > 8) {
    return OutOfRangeError("contacts (m)", p.contacts, "an integer from 2 to 8");
  }
  if (absl::Status s = ValidateObjectiveParameters(p.objective()); !s.ok()) return s;
  if (p.coarsening_steps < 0 || p.coarsening_steps > 20) {
    return OutOfRangeError("coarsening_steps (u)", p.coarsening_steps, "an integer from 0 to 20");
  }
  if (p.top_faces < 4 || p.top_faces > 10'000'000) {
    return OutOfRangeError("top_faces (o)", p.top_faces, "an integer from 4 to 10,000,000");
  }
  if (p.eta < 1 || p.eta > 4) return OutOfRangeError("eta", p.eta, "an integer from 1 to 4");
  if (p.reach_mode != ReachMode::kStrict && p.reach_mode != ReachMode::kPaper) {
    return OutOfRangeError("reach_mode", static_cast<int>(p.reach_mode), "STRICT or PAPER");
  }
  if (p.max_moved_contacts < 0 || p.max_moved_contacts > kMaxContacts) {
    return OutOfRangeError("max_moved_contacts", p.max_moved_contacts,
                           "an integer from 0 (automatic) to 8");
  }
  if (p.max_candidates_per_step < 1 || p.max_candidates_per_step > 10'000'000'000) {
    return OutOfRangeError("max_candidates_per_step", p.max_candidates_per_step,
                           "an integer from 1 to 10^10");
  }
  if (p.max_steps_per_level < 1) {
    return OutOfRangeError("max_steps_per_level", p.max_steps_per_level, "at least 1");
  }
  return absl::OkStatus();
}

MoveSchedule MovedContactsPerStep(const SolverParameters& params,
                                  absl::Span<const int64_t> step_grasps) {
  const int m = params.contacts;
  if (params.max_moved_contacts > 0) {
    const int k = std::min(params.max_moved_contacts, m);
    return {k, k, 0};
  }
  if (m <= 3) {
    const int k = step_grasps[m] <= kAutoFullProductLimit ? m : 2;
    return {k, k, 0};
  }
  if (step_grasps[3] <= kAutoWiderMovesLimit) return {2, 3, 2};
  return {2, 2, 0};
}

}  // namespace graspd
