#include "server/rpc/service_context.h"

#include <chrono>
#include <optional>
#include <utility>

#include "server/security.h"

namespace graspd::server {

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

void LogRequest(const ServiceContext& service, RequestLog entry, const grpc::Status& status,
                ServiceClock::time_point start) {
  entry.code = static_cast<absl::StatusCode>(status.error_code());
  entry.error = status.error_message();
  const double seconds = SecondsSince(start);
  entry.ms = 1e3 * seconds;
  service.stats.RecordRequest(entry.rpc, entry.code, seconds);
  service.Log(FormatRequestLog(entry));
}

// The trailers would reach the client even when the call fails before any message, but a call
// that fails before any message sends the initial metadata in its trailers-only response:
// adding the id to the trailers too would send the header twice.
std::string TakeRequestId(grpc::CallbackServerContext& context) {
  std::optional<absl::string_view> client_id;
  const auto& metadata = context.client_metadata();
  if (auto it = metadata.find(kRequestIdKey); it != metadata.end()) {
    client_id = absl::string_view(it->second.data(), it->second.size());
  }
  std::string id = ChooseRequestId(client_id);
  context.AddInitialMetadata(kRequestIdKey, id);
  return id;
}

// It runs first thing in every reactor rather than in a grpc::AuthMetadataProcessor (which
// runs only on secure credentials, so a token on a plaintext port behind a TLS-terminating
// proxy would be impossible, and which would gate the health service too) or a server
// interceptor (which cannot end a call with a status of its own): this way every RPC, the
// streaming ones included, ends with UNAUTHENTICATED and a message saying what to send, and is
// logged and counted like any other failure. The token itself is only hashed and compared
// (server/security.h), never logged or echoed.
grpc::Status Authenticate(const ServiceContext& service,
                          const grpc::CallbackServerContext& context) {
  const BearerTokenAuth* auth = service.options.auth;
  if (auth == nullptr) return grpc::Status::OK;
  std::optional<absl::string_view> authorization;
  const auto& metadata = context.client_metadata();
  if (auto it = metadata.find(kAuthorizationKey); it != metadata.end()) {
    authorization = absl::string_view(it->second.data(), it->second.size());
  }
  const absl::Status status = auth->Check(authorization);
  if (status.ok()) return grpc::Status::OK;
  return {grpc::StatusCode::UNAUTHENTICATED, std::string(status.message())};
}

void CopyDeadline(const grpc::CallbackServerContext& context, StopToken* stop) {
  const auto deadline = context.deadline();
  const auto now = std::chrono::system_clock::now();
  if (deadline >= now + std::chrono::hours(24 * 365)) return;  // effectively none
  stop->SetDeadline(ServiceClock::now() +
                    std::chrono::duration_cast<ServiceClock::duration>(deadline - now));
}

void CollectStats(const ServiceContext& service, v1::GetServerStatsResponse* out) {
  service.stats.FillResponse(out);
  out->set_in_flight_calls(service.drain.in_flight());
  WorkerPoolStatsToProto(service.pool.stats(), out->mutable_worker_pool());
  out->clear_cache_tiers();
  AddCacheTier("mesh_store", service.meshes.stats(), out);
  AddCacheTier("hierarchy_cache", service.hierarchies.stats(), out);
  if (service.options.extra_stats) service.options.extra_stats(out);
}

}  // namespace graspd::server
