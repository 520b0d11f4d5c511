// Linearised Coulomb friction cones and their wrenches (SPEC.md, "Grasp quality").
#pragma once

#include <vector>

#include "absl/status/status.h"
#include "absl/types/span.h"
#include "core/common/eigen_types.h"

namespace graspd {

// How a fingertip touches the surface (SPEC.md).
enum class ContactModel {
  // The paper's point contact with Coulomb friction: k cone-edge wrenches per contact.
  kPoint,
  // A soft finger: the point contact plus torsional friction about the normal, up to gamma
  // times the normal force. Two point contacts can never resist torque about the line through
  // them; two soft fingers can, which is what a parallel-jaw gripper's pads do.
  kSoftFinger,
};

// The documented range of the torsional coefficient gamma, normalised length units (torsional
// moment per unit normal force; the object's radius is 1). Physical pads are far below 1: a
// 5 mm pad at mu = 1 on a 15 cm object is about 0.05.
inline constexpr double kMaxTorsionalFriction = 1.0;

// Physical parameters of Q_mu. Defaults are the paper's.
struct FrictionModel {
  double mu = 1.0;                     // Coulomb friction coefficient, 0..100
  int cone_edges = 8;                  // k, 3..64
  Vec3 center_of_mass = Vec3::Zero();  // z, in level 0's normalised frame
  double torque_scale = 1.0;           // rho, > 0
  ContactModel contact_model = ContactModel::kPoint;
  double torsional_friction = 0.05;  // gamma, 0..kMaxTorsionalFriction; used by kSoftFinger only
};

// OK, or INVALID_ARGUMENT naming the first parameter out of its documented range.
absl::Status ValidateFrictionModel(const FrictionModel& model);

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
