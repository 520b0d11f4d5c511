#include "core/quality/contact_wrenches.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"

namespace graspd {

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
