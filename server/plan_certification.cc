#include "server/plan_certification.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/quality/objective.h"
#include "core/search/level_objective.h"

namespace graspd::server {

absl::StatusOr<CertifyBudget> MakeCertifyBudget(double seconds, int64_t nodes,
                                                const char* field_prefix) {
  if (!std::isfinite(seconds) || seconds < 0 || seconds > kMaxCertifySeconds) {
    return absl::InvalidArgumentError(
        absl::StrCat(field_prefix, "seconds = ", seconds, " is out of range: it must be from 0 to ",
                     kMaxCertifySeconds, " (0 = no time limit; with nodes 0 too, ",
                     kDefaultCertifySeconds, " s)"));
  }
  if (nodes < 0 || nodes > kMaxCertifyNodes) {
    return absl::InvalidArgumentError(
        absl::StrCat(field_prefix, "nodes = ", nodes,
                     " is out of range: it must be from 0 (no node limit) to 1,000,000,000"));
  }
  CertifyBudget budget{.seconds = seconds, .nodes = nodes};
  if (seconds == 0 && nodes == 0) budget.seconds = kDefaultCertifySeconds;
  return budget;
}

bool ProgressThrottle::Admit(double seconds) {
  if (sent_any_ && seconds - last_sent_ < min_interval_) return false;
  sent_any_ = true;
  last_sent_ = seconds;
  return true;
}

namespace {

// The certificate's grasp as the planner reports a level-0 grasp, scored by the exact
// evaluator in ascending face order (as the planner and EvaluateGrasp score it).
GraspReport CertificateGrasp(const MeshHierarchy& hierarchy, const SolverParameters& params,
                             const GraspFaces& faces) {
  const ContactSurface& surface = hierarchy.level(0).contacts;
  std::vector<Vec3> contacts;
  std::vector<Vec3> normals;
  for (int32_t f : faces) {
    contacts.push_back(surface.midpoint(f));
    normals.push_back(surface.inward_normal(f));
  }
  const GraspMetrics metrics =
      EvaluateGraspMetrics(contacts, normals, params.friction, params.reach_bound, params.alpha);
  const ObjectiveValue value{.theta = metrics.theta,
                             .q = metrics.q,
                             .reachability = metrics.reachability,
                             .force_closed = metrics.force_closed};
  return MakeGraspReport(hierarchy, 0, faces, value, params.reach_bound);
}

}  // namespace

absl::StatusOr<PlanCertification> CertifyPlannedAnswer(
    const MeshHierarchy& hierarchy, const SolverParameters& params, const GraspReport& answer,
    const CertifyBudget& budget, const StopToken* stop, const CertifyProgressCallback& on_update) {
  if (answer.level != 0) {
    return absl::InvalidArgumentError("only a level-0 answer can be certified");
  }
  ProgressThrottle throttle(kBoundUpdateIntervalSeconds);
  CertifyProgress last_sent;
  bool sent_any = false;
  auto send = [&](const CertifyProgress& progress) {
    on_update(progress);
    last_sent = progress;
    sent_any = true;
  };
  BoundOptions options{.max_seconds = budget.seconds,
                       .max_nodes = budget.nodes,
                       // Only a reachable answer's Q is a Q some reachable grasp reaches.
                       .known_q = answer.reachable ? std::max(0.0, answer.q) : 0.0,
                       .stop = stop};
  if (on_update) {
    options.on_progress = [&](const BoundProgress& p) {
      if (!throttle.Admit(p.seconds)) return;
      send({.upper_bound = p.upper_bound,
            .incumbent_q = p.incumbent,
            .gap = OptimalityGap(p.upper_bound, p.incumbent),
            .nodes = p.nodes,
            .evaluations = p.evaluations,
            .seconds = p.seconds});
    };
  }
  absl::StatusOr<BoundResult> bound =
      CertifyOptimalityBound(hierarchy.level(0).contacts, params, options);
  if (!bound.ok()) return bound.status();

  PlanCertification out;
  out.best = answer;
  if (!bound->best_faces.empty()) {
    GraspReport found = CertificateGrasp(hierarchy, params, bound->best_faces);
    if (found.reachable && BetterAnswer(found, answer, params)) {
      out.best = std::move(found);
      out.from_certificate = true;
    }
  }
  const double best_q = out.best.reachable ? out.best.q : 0.0;
  // max(): the bound holds for every reachable grasp, best included; it guards against the
  // last bit of rounding between the search's evaluator and the report's.
  out.upper_bound = std::max(bound->upper_bound, best_q);
  out.gap = OptimalityGap(out.upper_bound, best_q);
  out.exact = bound->exact;
  out.nodes = bound->nodes;
  out.evaluations = bound->evaluations;
  out.seconds = bound->seconds;
  if (on_update) {
    const CertifyProgress final_update{.upper_bound = out.upper_bound,
                                       .incumbent_q = best_q,
                                       .gap = out.gap,
                                       .nodes = out.nodes,
                                       .evaluations = out.evaluations,
                                       .seconds = out.seconds};
    // The search reports its end itself; send it unless that exact update went out already.
    if (!sent_any || last_sent.upper_bound != final_update.upper_bound ||
        last_sent.nodes != final_update.nodes ||
        last_sent.incumbent_q != final_update.incumbent_q) {
      send(final_update);
    }
  }
  return out;
}

}  // namespace graspd::server
