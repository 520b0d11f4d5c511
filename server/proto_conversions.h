// Translation between core types and graspd.v1 messages, at the service's edge (core/ never
// sees protobuf). The value types' conversions, both ways, are the shared ones of
// proto/conversions/value_conversions.h (the client uses the same functions), brought into this
// namespace; the rest is the server's own: budgets, certificates, stored meshes' stats, status.
//
//   ASSIGN_OR_RETURN(graspd::SolverParameters params,
//   SolverParametersFromProto(request.parameters())); graspd::v1::LevelUpdate update;
//   LevelUpdateToProto(report, &update);
#pragma once

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/mesh/mesh_format.h"
#include "core/quality/contact_wrenches.h"
#include "core/search/budget_planner.h"
#include "core/search/multilevel_solver.h"
#include "core/search/restarts.h"
#include "core/search/solver_parameters.h"
#include "graspd/v1/graspd.pb.h"
#include "proto/conversions/value_conversions.h"
#include "server/mesh_store.h"
#include "server/plan_certification.h"

namespace graspd::server {

// SolverParametersFromProto and QualityParametersFromProto validate; InitMethodFromProto(method,
// has_initial_faces) reads a request's init_method; MeshFormatFromProto guesses from the file
// name when the format is unset (value_conversions.h).
using wire::BestUpdateToProto;
using wire::EvaluationsToProto;
using wire::GraspToProto;
using wire::InitMethodFromProto;
using wire::InitMethodToProto;
using wire::LevelUpdateToProto;
using wire::MeshFormatFromProto;
using wire::QualityParametersFromProto;
using wire::RunResultToProto;
using wire::SolverParametersFromProto;
using wire::Vec3FromProto;
using wire::Vec3ToProto;

// Unset fields are 0 (no limit); InvalidArgument for a budget message with neither field above
// 0 or a value out of range (ValidatePlanBudget).
absl::StatusOr<PlanBudget> PlanBudgetFromProto(const v1::PlanBudget& proto);

// PlanRequest.certify: unset or 0 fields as CertifyOptions documents; InvalidArgument naming
// the field and its range for a value out of range (MakeCertifyBudget).
absl::StatusOr<CertifyBudget> CertifyBudgetFromProto(const v1::CertifyOptions& proto);
void CertifyProgressToProto(const CertifyProgress& progress, v1::BoundUpdate* out);
// PlanResult.optimality (the certified best grasp itself goes to PlanResult.best).
void OptimalityToProto(const PlanCertification& certification, v1::Optimality* out);

// Stats of a stored mesh, its normalised frame's centre included.
void MeshStatsToProto(const MeshRecord& record, v1::MeshStats* out);

}  // namespace graspd::server
