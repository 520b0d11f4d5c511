// Reachability R (Eq. 1) and the objective theta (Eq. 2) the search maximises.
#pragma once

#include "absl/status/status.h"
#include "absl/types/span.h"
#include "core/common/eigen_types.h"
#include "core/quality/contact_wrenches.h"
#include "core/quality/objective_parameters.h"

namespace graspd {

// R(g) = (1/m) sum_i ||p_i - psi||, psi the centroid of the contacts.
double Reachability(absl::Span<const Vec3> contacts);

// The reachability penalty of Eq. 2: exp(alpha (R - r)) - 1 if R > r, else 0.
double ReachabilityPenalty(double reachability, double r, double alpha);

// theta = Q - ReachabilityPenalty(R, r, alpha).
inline double Objective(double q, double reachability, double r, double alpha) {
  return q - ReachabilityPenalty(reachability, r, alpha);
}

struct GraspMetrics {
  double q = 0.0;
  double reachability = 0.0;
  double theta = 0.0;
  bool force_closed = false;
};

// Everything about one grasp given as contacts and inward unit normals (normalised frame),
// with the exact evaluator. Convenience for callers scoring their own grasps.
GraspMetrics EvaluateGraspMetrics(absl::Span<const Vec3> contacts, absl::Span<const Vec3> normals,
                                  const FrictionModel& model, double r, double alpha);

}  // namespace graspd
