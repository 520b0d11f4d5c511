// The client's side of the wire: core parameter types into request messages, and response
// messages back into the core library's report types, so that results from a server and from
// an in-process solve are handled (printed, written as JSON) by the same code.
#pragma once

#include "core/mesh/mesh_format.h"
#include "core/search/multilevel_solver.h"
#include "core/search/solver_parameters.h"
#include "graspd/v1/graspd.pb.h"

namespace graspd::client {

v1::MeshFormat MeshFormatToProto(MeshFormat format);

// Every field set explicitly, so the server solves exactly `params` whatever its defaults.
void SolverParametersToProto(const SolverParameters& params, v1::SolverParameters* out);
// The Q, R and theta parameters of `params` (EvaluateGrasp).
void QualityParametersToProto(const SolverParameters& params, v1::GraspQualityParameters* out);

// Where a run started (RunResult.start, BestUpdate.start); unset or unknown reads as random.
InitMethod InitMethodFromProto(v1::InitMethod method);
GraspReport GraspReportFromProto(const v1::Grasp& grasp);
LevelReport LevelReportFromProto(const v1::LevelUpdate& update);
// The run's outcome; RunResult::levels is left empty (the levels arrive as LevelUpdates).
RunResult RunResultFromProto(const v1::RunResult& run);

}  // namespace graspd::client
