// What the service's pipelines (plan_pipeline.h, evaluate_pipeline.h) and its gRPC reactors
// (rpc/) share, written once: the errors a call answers with and the names the request log
// gives a cache's answer. No gRPC here: the codes are absl's, which the shell maps one to one.
//
//   if (absl::Status id = CheckMeshId("mesh_id", request.mesh_id()); !id.ok()) return id;
//   if (record == nullptr) return MeshNotFound(request.mesh_id());
#pragma once

#include <chrono>
#include <exception>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "core/common/stop_token.h"
#include "server/drain_gate.h"
#include "server/single_flight_cache.h"

namespace graspd::server {

using ServiceClock = std::chrono::steady_clock;

double SecondsSince(ServiceClock::time_point start);

// Milliseconds with one decimal, as the request log prints durations.
std::string Millis(double seconds);

// The request log's word for where a cache's answer came from (load=, hierarchy=).
absl::string_view SourceName(CacheSource source);

// InvalidArgument unless `mesh_id` looks like an id UploadMesh returns (so a typo is not
// answered with "upload it"); OK otherwise.
absl::Status CheckMeshId(absl::string_view field, absl::string_view mesh_id);

// NotFound, saying to upload the mesh first.
absl::Status MeshNotFound(absl::string_view mesh_id);

// Unavailable: the server drains and admits no new call.
absl::Status DrainingStatus();

// Why a stopped call stopped: its deadline, the server's shutdown (DrainGate::CutOff), or its
// client.
absl::Status StoppedStatus(const StopToken& stop, const DrainGate& drain);

// Runs `body` (returning absl::Status), turning any exception into Internal: no exception may
// leave a pipeline or reach gRPC.
template <typename Body>
absl::Status GuardedStatus(Body&& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("internal error: ", e.what()));
  } catch (...) {
    return absl::InternalError("internal error: unknown exception");
  }
}

}  // namespace graspd::server
