#include "core/quality/objective_parameters.h"

#include <cmath>

#include "core/common/out_of_range.h"

namespace graspd {

absl::Status ValidateObjectiveParameters(const ObjectiveParameters& p) {
  if (absl::Status s = ValidateFrictionModel(p.friction); !s.ok()) return s;
  if (!std::isfinite(p.alpha) || p.alpha <= 0 || p.alpha > 1000) {
    return OutOfRangeError("alpha", p.alpha, "positive and at most 1000");
  }
  if (!std::isfinite(p.reach_bound) || p.reach_bound <= 0 || p.reach_bound > 100) {
    return OutOfRangeError("reach_bound (r)", p.reach_bound, "positive and at most 100");
  }
  return absl::OkStatus();
}

}  // namespace graspd
