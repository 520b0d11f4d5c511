#include "core/quality/contact_wrenches.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace graspd {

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
}

std::vector<Vec6> GraspWrenches(absl::Span<const Vec3> contacts, absl::Span<const Vec3> normals,
                                const FrictionModel& model) {
  std::vector<Vec6> wrenches;
  wrenches.reserve(contacts.size() * static_cast<size_t>(model.cone_edges));
  for (size_t i = 0; i < contacts.size(); ++i) {
    AppendContactWrenches(contacts[i], normals[i], model, &wrenches);
  }
  return wrenches;
}

}  // namespace graspd
