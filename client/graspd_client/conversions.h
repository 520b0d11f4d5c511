// The client's side of the wire: core parameter types into request messages, and response
// messages back into the core library's report types, so that results from a server and from
// an in-process solve are handled (printed, written as JSON) by the same code. These are the
// shared conversions of proto/conversions/value_conversions.h (the server reads requests and
// writes replies with their inverses), brought into this namespace:
// - SolverParametersToProto sets every field explicitly, so the server solves exactly `params`
//   whatever its defaults; QualityParametersToProto takes the Q, R and theta parameters of
//   `params` (EvaluateGrasp); MeshFormatToProto maps kAuto to MESH_FORMAT_UNSPECIFIED;
// - InitMethodFromProto(method) is where a run started (RunResult.start, BestUpdate.start),
//   unset or unknown reading as random; RunResultFromProto leaves RunResult::levels empty (the
//   levels arrive as LevelUpdates).
#pragma once

#include "proto/conversions/value_conversions.h"

namespace graspd::client {

using wire::BestUpdateFromProto;
using wire::GraspReportFromProto;
using wire::InitMethodFromProto;
using wire::LevelReportFromProto;
using wire::MeshFormatToProto;
using wire::QualityParametersToProto;
using wire::RunResultFromProto;
using wire::SolverParametersToProto;

}  // namespace graspd::client
