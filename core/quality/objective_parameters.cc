#include "core/quality/objective_parameters.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace graspd {

absl::Status ValidateObjectiveParameters(const ObjectiveParameters& p) {
  if (absl::Status s = ValidateFrictionModel(p.friction); !s.ok()) return s;
  if (!std::isfinite(p.alpha) || p.alpha <= 0 || p.alpha > 1000) {
    return absl::InvalidArgumentError(absl::StrCat(
        "alpha = ", p.alpha, " is out of range: it must be positive and at most 1000."));
  }
  if (!std::isfinite(p.reach_bound) || p.reach_bound <= 0 || p.reach_bound > 100) {
    return absl::InvalidArgumentError(absl::StrCat("reach_bound (r) = ", p.reach_bound,
                                                   " is out of range: it must be positive and at "
                                                   "most 100."));
  }
  return absl::OkStatus();
}

}  // namespace graspd
