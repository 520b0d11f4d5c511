// Every parameter of the multilevel solver, with the paper's defaults (Sec. V), and their
// validation. The service and the CLI both fill this struct.
#pragma once

#include <cstdint>

#include "absl/status/status.h"
#include "core/quality/contact_wrenches.h"

namespace graspd {

struct SolverParameters {
  int contacts = 3;          // m: contacts per grasp, 2..8
  FrictionModel friction;    // mu = 1, k = 8 cone edges, z = origin, rho = 1
  double alpha = 4.0;        // penalty factor of Eq. 2, > 0
  double reach_bound = 0.5;  // r of Eq. 2 (normalised units), > 0
  int coarsening_steps = 4;  // u: levels above the input mesh
  int64_t top_faces = 100;   // o: faces wanted at the top level
  int eta = 1;               // neighbourhood order of Eq. 4, 1..4
  bool adaptive = true;      // use eta = max(eta, 2) while the grasp is not force-closed

  // Safety limits, not part of the paper. A hill-climbing step whose neighbourhood product
  // (Eq. 4) has more grasps than this fails with ResourceExhausted instead of running for hours.
  int64_t max_candidates_per_step = 20'000'000;
  int max_steps_per_level = 10'000;  // hill climbing stops here even if it could still improve
};

// InvalidArgument naming the parameter, its value and the allowed range.
absl::Status ValidateSolverParameters(const SolverParameters& params);

}  // namespace graspd
