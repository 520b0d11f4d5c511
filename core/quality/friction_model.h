// The friction model of a contact (SPEC.md, "Grasp quality"): a value type with its
// validation, on its own so that code that only passes parameters around (the clients, the
// proto conversions) needs no wrench or quality code.
#pragma once

#include "absl/status/status.h"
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

}  // namespace graspd
