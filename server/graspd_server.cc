#include "server/graspd_server.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "proto/linked_descriptors.h"
#include "server/metrics_exposition.h"
#include "server/server_stats.h"

namespace graspd::server {
namespace {

// Client keepalive pings may come this often, also without calls (more often: GOAWAY).
constexpr int kMinClientPingIntervalMs = 10'000;

bool WritePortFile(const std::string& path, int port) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << port << "\n";
    if (!out.good()) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

// The shared store as two GetServerStats tiers. Redis keeps no byte count we could read
// cheaply, so bytes_used and capacity_bytes stay 0.
void AddRedisTier(const char* name, const RedisTierStats& stats, v1::GetServerStatsResponse* out) {
  v1::CacheTierStats* tier = out->add_cache_tiers();
  tier->set_name(name);
  tier->set_hits(stats.hits);
  tier->set_misses(stats.misses);
  tier->set_builds(stats.puts);
  tier->set_build_failures(stats.errors);
  tier->set_evictions(stats.discarded);
}
void AddRedisTiers(const RedisStoreStats& stats, v1::GetServerStatsResponse* out) {
  AddRedisTier("redis_mesh", stats.mesh, out);
  AddRedisTier("redis_hierarchy", stats.hierarchy, out);
}

}  // namespace

GraspdServer::GraspdServer(GraspdServerOptions options) : options_(std::move(options)) {
  if (!options_.auth_tokens.empty()) {
    auth_ = std::make_unique<BearerTokenAuth>(options_.auth_tokens);
  }
  pool_ = std::make_unique<WorkerPool>(
      WorkerPoolOptions{.threads = options_.workers, .queue_capacity = options_.queue});
  // The shared tier (--redis), behind both local caches; it outlives them. Connects lazily.
  if (options_.redis.has_value()) {
    redis_ = std::make_unique<RedisBlobStore>(*options_.redis);
    std::cerr << "graspd: shared cache redis " << redis_->address() << " (ttl "
              << options_.redis->ttl.count() << " s, entries up to "
              << options_.redis->max_entry_bytes << " bytes)" << std::endl;
  }
  meshes_ = std::make_unique<MeshStore>(
      MeshStoreOptions{.capacity_bytes = options_.mesh_bytes,
                       .max_faces = options_.max_faces,
                       .max_decompressed_bytes = static_cast<int64_t>(options_.max_upload_bytes),
                       .shared = redis_.get()});
  hierarchies_ = std::make_unique<HierarchyCache>(options_.cache_bytes, redis_.get());
  service_ = std::make_unique<GraspPlannerService>(
      meshes_.get(), hierarchies_.get(), pool_.get(),
      GraspPlannerServiceOptions{.max_upload_bytes = options_.max_upload_bytes,
                                 .max_inline_bytes = options_.max_inline_bytes,
                                 .log = options_.request_log,
                                 .extra_stats =
                                     [this](v1::GetServerStatsResponse* out) {
                                       if (redis_ != nullptr) AddRedisTiers(redis_->stats(), out);
                                     },
                                 .auth = auth_.get()});
}

absl::StatusOr<std::unique_ptr<GraspdServer>> GraspdServer::Start(GraspdServerOptions options) {
  std::unique_ptr<GraspdServer> server(new GraspdServer(std::move(options)));
  if (absl::Status listening = server->Listen(); !listening.ok()) {
    {
      absl::MutexLock lock(&server->drain_mu_);
      server->drained_ = true;  // nothing was served
    }
    server->StopEverything();
    return listening;
  }
  return server;
}

absl::Status GraspdServer::Listen() {
  // Keeps graspd.proto and health.proto linked in so reflection can describe both.
  for (const google::protobuf::FileDescriptor* file : graspd::proto::LinkedFileDescriptors()) {
    (void)file;
  }
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();

  grpc::ServerBuilder builder;
  builder.AddListeningPort(
      options_.address,
      options_.credentials != nullptr ? options_.credentials : grpc::InsecureServerCredentials(),
      &port_);
  // An inline mesh plus the rest of its PlanRequest (and any upload chunk up to 1 MiB).
  builder.SetMaxReceiveMessageSize(
      static_cast<int>(static_cast<int64_t>(options_.max_inline_bytes) + (int64_t{1} << 20)));
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, options_.max_concurrent_streams);
  // Keepalive (see server/main.cc): reap dead peers, tolerate well-behaved client pings.
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, options_.keepalive_seconds * 1000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS,
                             options_.keepalive_timeout_seconds * 1000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);  // server pings: no cap
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
                             kMinClientPingIntervalMs);
  if (options_.max_connection_idle_seconds > 0) {
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_IDLE_MS,
                               options_.max_connection_idle_seconds * 1000);
  }
  builder.RegisterService(service_.get());
  server_ = builder.BuildAndStart();
  if (server_ == nullptr || port_ == 0) {
    return absl::UnavailableError(absl::StrCat("cannot listen on ", options_.address));
  }
  // --health_address: a second server holding only the default health service (and
  // reflection, a global plugin), plaintext, for probes that cannot do TLS or send tokens. It
  // mirrors the main server's health: SERVING now, NOT_SERVING from the start of a drain.
  if (!options_.health_address.empty()) {
    grpc::ServerBuilder health_builder;
    int health_port = 0;
    health_builder.AddListeningPort(options_.health_address, grpc::InsecureServerCredentials(),
                                    &health_port);
    health_server_ = health_builder.BuildAndStart();
    if (health_server_ == nullptr || health_port == 0) {
      return absl::UnavailableError(
          absl::StrCat("cannot listen on --health_address ", options_.health_address));
    }
    std::cerr << "graspd: health (plaintext, no token) on port " << health_port << std::endl;
  }
  // --metrics_address: Prometheus text on GET /metrics, the numbers GetServerStats reports.
  if (!options_.metrics_address.empty()) {
    absl::StatusOr<std::unique_ptr<MetricsHttpServer>> started =
        MetricsHttpServer::Start({.address = options_.metrics_address,
                                  .path = "/metrics",
                                  .content_type = kPrometheusContentType,
                                  .body = [this] {
                                    v1::GetServerStatsResponse stats;
                                    service_->CollectStats(&stats);
                                    return RenderPrometheusMetrics(stats);
                                  }});
    if (!started.ok()) {
      return absl::UnavailableError(
          absl::StrCat("--metrics_address: ", started.status().message()));
    }
    metrics_ = std::move(*started);
    if (!options_.metrics_port_file.empty() &&
        !WritePortFile(options_.metrics_port_file, metrics_->port())) {
      return absl::UnavailableError(
          absl::StrCat("--metrics_port_file: cannot write ", options_.metrics_port_file));
    }
    std::cerr << "graspd: metrics (Prometheus, plaintext HTTP, no token) on port "
              << metrics_->port() << " path /metrics" << std::endl;
  }
  // Last, once every port listens: whoever waits for the file may then use them all.
  if (!options_.port_file.empty() && !WritePortFile(options_.port_file, port_)) {
    return absl::UnavailableError(absl::StrCat("cannot write ", options_.port_file));
  }
  // Probes may ask for the whole server ("") or for the service by name.
  for (grpc::Server* s : {server_.get(), health_server_.get()}) {
    grpc::HealthCheckServiceInterface* health = s != nullptr ? s->GetHealthCheckService() : nullptr;
    if (health != nullptr) health->SetServingStatus(v1::GraspPlanner::service_full_name(), true);
  }
  std::cerr << "graspd listening on port " << port_ << " (" << pool_->threads() << " workers, "
            << options_.security_description
            << (auth_ != nullptr
                    ? absl::StrCat(", bearer token required: ", auth_->size(), " accepted")
                    : "")
            << ")" << std::endl;
  if (auth_ != nullptr && options_.security_description == "plaintext") {
    std::cerr << "graspd: warning: bearer tokens travel unencrypted without --tls_cert_file "
                 "(fine only behind a TLS-terminating proxy or on a trusted network)"
              << std::endl;
  }
  // The periodic stats line, until the server has stopped.
  stats_log_thread_ = std::thread([this] {
    const int period = options_.stats_log_seconds;
    if (period <= 0) return;
    while (!stop_stats_log_.WaitForNotificationWithTimeout(absl::Seconds(period))) {
      v1::GetServerStatsResponse stats;
      service_->CollectStats(&stats);
      std::cerr << FormatStatsLine(stats) << std::endl;
    }
  });
  return absl::OkStatus();
}

void GraspdServer::Drain(double grace_seconds) {
  absl::MutexLock lock(&drain_mu_);
  if (drained_) return;
  drained_ = true;
  for (grpc::Server* s : {server_.get(), health_server_.get()}) {
    grpc::HealthCheckServiceInterface* health = s != nullptr ? s->GetHealthCheckService() : nullptr;
    if (health != nullptr) health->Shutdown();  // NOT_SERVING while draining
  }
  // New calls are refused (UNAVAILABLE) while the ones in flight run on, for up to
  // `grace_seconds`; then Shutdown cancels whatever is left and closes the connections at
  // once (Shutdown with a later deadline would also wait for idle clients to answer gRPC's
  // graceful-GOAWAY ping, seconds per idle channel).
  const auto drain_start = std::chrono::steady_clock::now();
  DrainGate& drain = service_->drain();
  drain.StartDraining();
  const bool idle = drain.WaitUntilIdle(absl::Now() + absl::Seconds(grace_seconds));
  const int64_t cancelled = drain.in_flight();
  if (!idle) {
    // Stop the plans still running (within one hill-climbing step) so that they end with
    // UNAVAILABLE "retry" of our own; Shutdown then cancels whatever is left.
    drain.CutOff();
    drain.WaitUntilIdle(absl::Now() + absl::Seconds(2));
  }
  server_->Shutdown(std::chrono::system_clock::now());
  std::cerr << "graspd: drained in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - drain_start).count()
            << " s" << (idle ? "" : absl::StrCat(", cancelled ", cancelled, " calls still running"))
            << std::endl;
}

void GraspdServer::Wait() { server_->Wait(); }

void GraspdServer::StopEverything() {
  if (metrics_ != nullptr) metrics_->Stop();  // its callback reads the service
  const auto now = std::chrono::system_clock::now();
  if (server_ != nullptr) server_->Shutdown(now);
  if (health_server_ != nullptr) health_server_->Shutdown(now);
  if (!stop_stats_log_.HasBeenNotified()) stop_stats_log_.Notify();
  if (stats_log_thread_.joinable()) stats_log_thread_.join();
  pool_->Shutdown();
}

GraspdServer::~GraspdServer() {
  Drain(0);  // a no-op after Drain (or a failed Start)
  StopEverything();
  server_.reset();  // before the service it serves
  health_server_.reset();
}

}  // namespace graspd::server
