#include "core/quality/contact_wrenches.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"

namespace graspd {

absl::Status ValidateFrictionModel(const FrictionModel& f) {
  if (!std::isfinite(f.mu) || f.mu < 0 || f.mu > 100) {
    return absl::InvalidArgumentError(
        absl::StrCat("mu = ", f.mu,
                     " is out of range: it must be a finite friction coefficient from 0 to 100."));
  }
  if (f.cone_edges < 3 || f.cone_edges > 64) {
    return absl::InvalidArgumentError(
        absl::StrCat("cone_edges (k) = ", f.cone_edges,
                     " is out of range: it must be an integer from 3 to 64."));
  }
  if (!f.center_of_mass.allFinite() || f.center_of_mass.norm() > 1e3) {
    return absl::InvalidArgumentError(
        "center_of_mass must be finite and within 1000 normalised units of the origin.");
  }
  if (!std::isfinite(f.torque_scale) || f.torque_scale <= 0 || f.torque_scale > 1e6) {
    return absl::InvalidArgumentError(
        absl::StrCat("torque_scale (rho) = ", f.torque_scale,
                     " is out of range: it must be positive and at most 1e6."));
  }
  if (f.contact_model != ContactModel::kPoint && f.contact_model != ContactModel::kSoftFinger) {
    return absl::InvalidArgumentError(
        absl::StrCat("contact_model = ", static_cast<int>(f.contact_model),
                     " is not a contact model: it must be POINT or SOFT_FINGER."));
  }
  if (!std::isfinite(f.torsional_friction) || f.torsional_friction < 0 ||
      f.torsional_friction > kMaxTorsionalFriction) {
    return absl::InvalidArgumentError(absl::StrCat(
        "torsional_friction (gamma) = ", f.torsional_friction,
        " is out of range: it must be from 0 to ", kMaxTorsionalFriction,
        " (normalised units: torsional moment per unit normal force, the object's radius is 1)."));
  }
  return absl::OkStatus();
}

int WrenchesPerContact(const FrictionModel& model) {
  const bool torsional =
      model.contact_model == ContactModel::kSoftFinger && model.torsional_friction > 0;
  return model.cone_edges + (torsional ? 2 : 0);
}

void TangentBasis(const Vec3& n, Vec3* t1, Vec3* t2) {
  // The axis with the smallest |component|; ties go to the earlier axis.
  int axis = 0;
  double smallest = std::abs(n.x());
  for (int i = 1; i < 3; ++i) {
    if (std::abs(n[i]) < smallest) {
      smallest = std::abs(n[i]);
      axis = i;
    }
  }
  const Vec3 e = Vec3::Unit(axis);
  *t1 = n.cross(e).normalized();
  *t2 = n.cross(*t1);
}

void AppendContactWrenches(const Vec3& p, const Vec3& n, const FrictionModel& model,
                           std::vector<Vec6>* wrenches) {
  Vec3 t1;
  Vec3 t2;
  TangentBasis(n, &t1, &t2);
  const int k = model.cone_edges;
  const Vec3 lever = p - model.center_of_mass;
  const double inv_rho = 1.0 / model.torque_scale;
  for (int j = 0; j < k; ++j) {
    const double angle = 2.0 * std::numbers::pi * static_cast<double>(j) / static_cast<double>(k);
    const Vec3 f = n + model.mu * (std::cos(angle) * t1 + std::sin(angle) * t2);
    Vec6 w;
    w.head<3>() = f;
    w.tail<3>() = lever.cross(f) * inv_rho;
    wrenches->push_back(w);
  }
  if (WrenchesPerContact(model) == k) return;
  const Vec3 normal_torque = lever.cross(n);
  for (const double s : {1.0, -1.0}) {
    Vec6 w;
    w.head<3>() = n;
    w.tail<3>() = (normal_torque + s * model.torsional_friction * n) * inv_rho;
    wrenches->push_back(w);
  }
}

std::vector<Vec6> GraspWrenches(absl::Span<const Vec3> contacts, absl::Span<const Vec3> normals,
                                const FrictionModel& model) {
  std::vector<Vec6> wrenches;
  wrenches.reserve(contacts.size() * static_cast<size_t>(WrenchesPerContact(model)));
  for (size_t i = 0; i < contacts.size(); ++i) {
    AppendContactWrenches(contacts[i], normals[i], model, &wrenches);
  }
  return wrenches;
}

}  // namespace graspd
