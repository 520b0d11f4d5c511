// The parameters of Q, R and theta (Eq. 2) and their validation: a value type, on its own so
// that code that only passes parameters around needs no quality code.
#pragma once

#include "absl/status/status.h"
#include "core/quality/friction_model.h"

namespace graspd {

// What Q, R and theta depend on: the friction model and Eq. 2's alpha and r (normalised units).
struct ObjectiveParameters {
  FrictionModel friction;    // ValidateFrictionModel's ranges
  double alpha = 4.0;        // penalty factor of Eq. 2: positive, at most 1000
  double reach_bound = 0.5;  // r of Eq. 2: positive, at most 100
};

// The one place these rules live (the solver, the service and graspctl all use it):
// InvalidArgument naming the parameter, its value and the allowed range.
absl::Status ValidateObjectiveParameters(const ObjectiveParameters& params);

}  // namespace graspd
