#include "core/quality/friction_model.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/common/out_of_range.h"

namespace graspd {

absl::Status ValidateFrictionModel(const FrictionModel& f) {
  if (!std::isfinite(f.mu) || f.mu < 0 || f.mu > 100) {
    return OutOfRangeError("mu", f.mu, "a finite friction coefficient from 0 to 100");
  }
  if (f.cone_edges < 3 || f.cone_edges > 64) {
    return OutOfRangeError("cone_edges (k)", f.cone_edges, "an integer from 3 to 64");
  }
  if (!f.center_of_mass.allFinite() || f.center_of_mass.norm() > 1e3) {
    return absl::InvalidArgumentError(
        "center_of_mass must be finite and within 1000 normalised units of the origin.");
  }
  if (!std::isfinite(f.torque_scale) || f.torque_scale <= 0 || f.torque_scale > 1e6) {
    return OutOfRangeError("torque_scale (rho)", f.torque_scale, "positive and at most 1e6");
  }
  if (f.contact_model != ContactModel::kPoint && f.contact_model != ContactModel::kSoftFinger) {
    return absl::InvalidArgumentError(
        absl::StrCat("contact_model = ", static_cast<int>(f.contact_model),
                     " is not a contact model: it must be POINT or SOFT_FINGER."));
  }
  if (!std::isfinite(f.torsional_friction) || f.torsional_friction < 0 ||
      f.torsional_friction > kMaxTorsionalFriction) {
    return OutOfRangeError(
        "torsional_friction (gamma)", f.torsional_friction,
        absl::StrCat("from 0 to ", kMaxTorsionalFriction,
                     " (normalised units: torsional moment per unit normal force, the object's "
                     "radius is 1)"));
  }
  return absl::OkStatus();
}

}  // namespace graspd
