// graspd.v1 messages <-> the core value types (core/mesh/mesh_format.h,
// core/search/solver_parameters.h, core/search/solver_reports.h), both ways: what a client
// sends is read back by the server with the inverse function, and what the server sends is
// read back by the client. Parameters read from requests take the paper's defaults for unset
// fields and are validated; everything else is a plain field-by-field copy.
//
//   v1::PlanRequest request;
//   wire::SolverParametersToProto(params, request.mutable_parameters());    // client
//   ASSIGN_OR_RETURN(SolverParameters p,
//                    wire::SolverParametersFromProto(request.parameters()));  // server
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "core/common/eigen_types.h"
#include "core/mesh/mesh_format.h"
#include "core/quality/objective_parameters.h"
#include "core/search/solver_parameters.h"
#include "core/search/solver_reports.h"
#include "graspd/v1/graspd.pb.h"

namespace graspd::wire {

void Vec3ToProto(const Vec3& v, v1::Vec3* out);
Vec3 Vec3FromProto(const v1::Vec3& v);

// kAuto is MESH_FORMAT_UNSPECIFIED (the server then guesses from the file name or the bytes).
v1::MeshFormat MeshFormatToProto(MeshFormat format);
// The format hint: `format` if given, else guessed from `file_name` (kAuto if unknown).
// InvalidArgument for a value the enum does not have.
absl::StatusOr<MeshFormat> MeshFormatFromProto(v1::MeshFormat format, const std::string& file_name);

// Every field set explicitly, so the server solves exactly `params` whatever its defaults.
void SolverParametersToProto(const SolverParameters& params, v1::SolverParameters* out);
// Unset fields take SolverParameters' defaults (the paper's). InvalidArgument naming the field
// and its allowed range for a value out of range (ValidateSolverParameters).
absl::StatusOr<SolverParameters> SolverParametersFromProto(const v1::SolverParameters& proto);

// EvaluateGrasp's parameters: the Q, R and theta parameters, every field set explicitly.
void QualityParametersToProto(const ObjectiveParameters& params, v1::GraspQualityParameters* out);
void QualityParametersToProto(const SolverParameters& params, v1::GraspQualityParameters* out);
// Unset fields take the defaults; InvalidArgument as ValidateObjectiveParameters.
absl::StatusOr<ObjectiveParameters> QualityParametersFromProto(
    const v1::GraspQualityParameters& proto);

v1::InitMethod InitMethodToProto(InitMethod method);
// A request's init_method: kRandom / kKMeans / kGiven / kCoarseBest; UNSPECIFIED means kGiven
// iff `has_initial_faces`. InvalidArgument for POLISH or a value the enum does not have.
absl::StatusOr<InitMethod> InitMethodFromProto(v1::InitMethod method, bool has_initial_faces);
// Where a reported run started (RunResult.start, BestUpdate.start); unset or unknown reads as
// random.
InitMethod InitMethodFromProto(v1::InitMethod method);

void EvaluationsToProto(const EvaluationCounters& counters, v1::Evaluations* out);
EvaluationCounters EvaluationsFromProto(const v1::Evaluations& evaluations);

void GraspToProto(const GraspReport& grasp, v1::Grasp* out);
GraspReport GraspReportFromProto(const v1::Grasp& grasp);

void LevelUpdateToProto(const LevelReport& report, v1::LevelUpdate* out);
LevelReport LevelReportFromProto(const v1::LevelUpdate& update);
void BestUpdateToProto(const BestUpdate& best, v1::BestUpdate* out);
BestUpdate BestUpdateFromProto(const v1::BestUpdate& update);

// RunResult::levels is not sent (the levels go as LevelUpdates) and is left empty when read,
// as is `stopped`.
void RunResultToProto(const RunResult& run, v1::RunResult* out);
RunResult RunResultFromProto(const v1::RunResult& run);

}  // namespace graspd::wire
