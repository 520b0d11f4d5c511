#include "server/proto_conversions.h"

#include <string>

#include "absl/strings/str_cat.h"

namespace graspd::server {

absl::StatusOr<PlanBudget> PlanBudgetFromProto(const v1::PlanBudget& proto) {
  PlanBudget budget;
  budget.seconds = proto.seconds();
  budget.evaluations = proto.evaluations();
  const absl::Status status = ValidatePlanBudget(budget);
  if (!status.ok()) return status;
  if (!budget.active()) {
    return absl::InvalidArgumentError(
        "budget has neither seconds nor evaluations above 0: set one (or both), or leave the "
        "budget unset to run `restarts` runs");
  }
  return budget;
}

absl::StatusOr<CertifyBudget> CertifyBudgetFromProto(const v1::CertifyOptions& proto) {
  return MakeCertifyBudget(proto.seconds(), proto.nodes());
}

void CertifyProgressToProto(const CertifyProgress& progress, v1::BoundUpdate* out) {
  out->set_upper_bound(progress.upper_bound);
  out->set_incumbent_q(progress.incumbent_q);
  out->set_gap(progress.gap);
  out->set_nodes(progress.nodes);
  out->set_evaluations(progress.evaluations);
  out->set_elapsed_seconds(progress.seconds);
}

void OptimalityToProto(const PlanCertification& certification, v1::Optimality* out) {
  out->set_upper_bound(certification.upper_bound);
  out->set_gap(certification.gap);
  out->set_exact(certification.exact);
  out->set_nodes(certification.nodes);
  out->set_evaluations(certification.evaluations);
  out->set_seconds(certification.seconds);
  out->set_from_certificate(certification.from_certificate);
}

void MeshStatsToProto(const MeshRecord& record, v1::MeshStats* out) {
  const MeshLoadReport& report = record.loaded.report;
  out->set_vertices(record.stats.vertices);
  out->set_faces(record.stats.faces);
  out->set_bounding_radius(record.stats.bounding_radius);
  Vec3ToProto(record.stats.center, out->mutable_center_original());
  out->set_closed(record.stats.closed);
  out->set_boundary_edges(report.boundary_edges);
  out->set_non_manifold_edges(report.non_manifold_edges);
  out->set_degenerate_faces(report.degenerate_faces);
  out->set_reoriented_faces(report.reoriented_faces);
  out->set_flipped_inside_out(report.flipped_inside_out);
  out->set_bytes(static_cast<int64_t>(record.upload_bytes));
}

}  // namespace graspd::server
