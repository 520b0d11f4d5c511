#include "server/service_common.h"

#include <algorithm>

#include "absl/strings/str_format.h"

namespace graspd::server {

double SecondsSince(ServiceClock::time_point start) {
  return std::chrono::duration<double>(ServiceClock::now() - start).count();
}

std::string Millis(double seconds) { return absl::StrFormat("%.1f", 1e3 * seconds); }

absl::string_view SourceName(CacheSource source) {
  switch (source) {
    case CacheSource::kCache:
      return "cached";
    case CacheSource::kJoined:
      return "joined";
    case CacheSource::kBuilt:
      return "built";
    case CacheSource::kShared:
      return "redis";  // the only shared store (graspd --redis)
  }
  return "unknown";
}

absl::Status CheckMeshId(absl::string_view field, absl::string_view mesh_id) {
  const bool ok = mesh_id.size() == 64 && std::all_of(mesh_id.begin(), mesh_id.end(), [](char c) {
                    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
                  });
  if (ok) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(field,
                   " must be the 64 lower-case hex digits (SHA-256) that UploadMesh "
                   "returned; got ",
                   mesh_id.size(), " characters"));
}

absl::Status MeshNotFound(absl::string_view mesh_id) {
  return absl::NotFoundError(absl::StrCat(
      "mesh ", mesh_id, " is not known to this server; upload it with UploadMesh first"));
}

absl::Status DrainingStatus() {
  return absl::UnavailableError(
      "graspd is shutting down (draining): retry; another replica or the restarted server "
      "will serve the call");
}

absl::Status StoppedStatus(const StopToken& stop, const DrainGate& drain) {
  if (stop.DeadlinePassed()) return absl::DeadlineExceededError("deadline exceeded");
  if (drain.cut_off()) {
    return absl::UnavailableError(
        "graspd shut down before the call finished (its drain period, --grace_seconds, ran "
        "out): retry; another replica or the restarted server will serve the call");
  }
  return absl::CancelledError("cancelled by the client");
}

}  // namespace graspd::server
