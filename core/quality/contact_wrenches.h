// Linearised Coulomb friction cones and their wrenches (SPEC.md, "Grasp quality").
#pragma once

#include <vector>

#include "absl/types/span.h"
#include "core/common/eigen_types.h"

namespace graspd {

// Physical parameters of Q_mu. Defaults are the paper's.
struct FrictionModel {
  double mu = 1.0;                     // Coulomb friction coefficient, >= 0
  int cone_edges = 8;                  // k, >= 3
  Vec3 center_of_mass = Vec3::Zero();  // z, in level 0's normalised frame
  double torque_scale = 1.0;           // rho, > 0
};

// The tangent basis of SPEC.md: e = the axis with the smallest |n| component (x before y
// before z on ties), t1 = normalize(n x e), t2 = n x t1.
void TangentBasis(const Vec3& n, Vec3* t1, Vec3* t2);

// Appends the k wrenches w_j = (f_j, (p - z) x f_j / rho) of one contact at p with inward unit
// normal n, f_j = n + mu (cos(2 pi j / k) t1 + sin(2 pi j / k) t2), j = 0..k-1.
void AppendContactWrenches(const Vec3& p, const Vec3& n, const FrictionModel& model,
                           std::vector<Vec6>* wrenches);

// All m*k wrenches of a grasp, contact-major.
std::vector<Vec6> GraspWrenches(absl::Span<const Vec3> contacts, absl::Span<const Vec3> normals,
                                const FrictionModel& model);

}  // namespace graspd
