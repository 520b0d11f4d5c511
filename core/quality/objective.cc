#include "core/quality/objective.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/quality/grasp_quality.h"

namespace graspd {

double Reachability(absl::Span<const Vec3> contacts) {
  if (contacts.empty()) return 0.0;
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& p : contacts) centroid += p;
  centroid /= static_cast<double>(contacts.size());
  double sum = 0.0;
  for (const Vec3& p : contacts) sum += (p - centroid).norm();
  return sum / static_cast<double>(contacts.size());
}

double ReachabilityPenalty(double reachability, double r, double alpha) {
  if (reachability <= r) return 0.0;
  return std::expm1(alpha * (reachability - r));
}

GraspMetrics EvaluateGraspMetrics(absl::Span<const Vec3> contacts, absl::Span<const Vec3> normals,
                                  const FrictionModel& model, double r, double alpha) {
  thread_local QualityEvaluator evaluator;
  const std::vector<Vec6> wrenches = GraspWrenches(contacts, normals, model);
  GraspMetrics metrics;
  if (!wrenches.empty()) {
    const QualityResult quality = evaluator.Evaluate(wrenches);
    metrics.q = quality.q;
    metrics.force_closed = quality.force_closed;
  }
  metrics.reachability = Reachability(contacts);
  metrics.theta = Objective(metrics.q, metrics.reachability, r, alpha);
  return metrics;
}

}  // namespace graspd
