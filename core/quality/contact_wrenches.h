// Linearised Coulomb friction cones and their wrenches (SPEC.md, "Grasp quality").
#pragma once

#include <vector>

#include "absl/status/status.h"
#include "absl/types/span.h"
#include "core/common/eigen_types.h"
#include "core/quality/friction_model.h"

namespace graspd {

// Wrenches one contact contributes: k, plus the 2 torsional ones of a soft finger with
// gamma > 0. (At gamma = 0 those two are (n, (p - z) x n / rho), the mean of the k cone-edge
// wrenches: inside their hull, so they cannot change Q and are left out.)
int WrenchesPerContact(const FrictionModel& model);

// The tangent basis of SPEC.md: e = the axis with the smallest |n| component (x before y
// before z on ties), t1 = normalize(n x e), t2 = n x t1.
void TangentBasis(const Vec3& n, Vec3* t1, Vec3* t2);

// Appends the WrenchesPerContact(model) wrenches of one contact at p with inward unit normal n:
// w_j = (f_j, (p - z) x f_j / rho), f_j = n + mu (cos(2 pi j / k) t1 + sin(2 pi j / k) t2),
// j = 0..k-1; then, for a soft finger, (n, ((p - z) x n + s gamma n) / rho) for s = +1, -1.
void AppendContactWrenches(const Vec3& p, const Vec3& n, const FrictionModel& model,
                           std::vector<Vec6>* wrenches);

// All m * WrenchesPerContact(model) wrenches of a grasp, contact-major.
std::vector<Vec6> GraspWrenches(absl::Span<const Vec3> contacts, absl::Span<const Vec3> normals,
                                const FrictionModel& model);

}  // namespace graspd
