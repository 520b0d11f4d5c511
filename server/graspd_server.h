// The whole graspd server in one object: worker pool, mesh store, hierarchy cache (with the
// shared Redis tier if asked for), the GraspPlanner service with health and reflection on a
// gRPC server, and optionally a plaintext health-only port, the /metrics HTTP endpoint and the
// periodic stats log line. graspd's main() reads its flags into GraspdServerOptions and calls
// Start; tests start it in-process the same way.
//
//   absl::StatusOr<std::unique_ptr<GraspdServer>> server =
//       GraspdServer::Start({.address = "127.0.0.1:0", .workers = 2});
//   if (!server.ok()) ...;                       // e.g. the port is taken
//   Connect to 127.0.0.1:(*server)->port() ...;
//   (*server)->Drain(10.0);                      // refuse new calls, let in-flight ones end
//   (*server)->Wait();
//
// Start checks nothing graspd's flags check (ranges, address syntax): give it valid values.
// It writes to stderr what graspd writes at start-up and on shutdown ("graspd listening on
// port ...", "graspd: drained in ..."); the request log goes to `request_log`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/security/server_credentials.h"
#include "server/grasp_planner_service.h"
#include "server/hierarchy_cache.h"
#include "server/mesh_store.h"
#include "server/metrics_http_server.h"
#include "server/redis_blob_store.h"
#include "server/security.h"
#include "server/worker_pool.h"

namespace graspd::server {

// What graspd's flags configure (server/main.cc documents each), in their units.
struct GraspdServerOptions {
  std::string address = "127.0.0.1:50051";  // port 0 picks a free one (see port())
  int workers = 1;
  size_t queue = 16;
  size_t cache_bytes = size_t{512} << 20;
  size_t mesh_bytes = size_t{256} << 20;
  size_t max_upload_bytes = size_t{64} << 20;
  size_t max_inline_bytes = size_t{4} << 20;
  int64_t max_faces = MeshStoreOptions{}.max_faces;
  // Set: the shared cache of replicas (graspd --redis), behind both local caches.
  std::optional<RedisBlobStoreOptions> redis;
  int stats_log_seconds = 60;  // 0: never
  // Null: plaintext. `security_description` names it in the start-up line.
  std::shared_ptr<grpc::ServerCredentials> credentials;
  std::string security_description = "plaintext";
  // Not empty: every GraspPlanner call must send one of these bearer tokens.
  std::vector<std::string> auth_tokens;
  std::string health_address;   // empty: no health-only port
  std::string metrics_address;  // empty: no /metrics
  // If set, the bound ports are written there (the main one last, once every port listens).
  std::string metrics_port_file;
  std::string port_file;
  int max_concurrent_streams = 100;
  int keepalive_seconds = 60;
  int keepalive_timeout_seconds = 20;
  int max_connection_idle_seconds = 300;  // 0: never
  // One line per finished request (GraspPlannerServiceOptions::log). Default: stderr.
  std::function<void(absl::string_view)> request_log;
};

// Thread-safe: Drain and Wait may be called from different threads (a signal thread drains
// while main waits). Destroying a server that was not drained drains it with no grace.
class GraspdServer {
 public:
  // Builds everything and listens. Unavailable with the reason ("cannot listen on ...",
  // "cannot write ...", "--metrics_address: ...") if a port cannot be bound or a port file
  // cannot be written; nothing is left running then.
  static absl::StatusOr<std::unique_ptr<GraspdServer>> Start(GraspdServerOptions options);

  GraspdServer(const GraspdServer&) = delete;
  GraspdServer& operator=(const GraspdServer&) = delete;
  ~GraspdServer();

  int port() const { return port_; }  // the bound gRPC port
  int metrics_port() const { return metrics_ == nullptr ? 0 : metrics_->port(); }
  GraspPlannerService& service() { return *service_; }

  // Health turns NOT_SERVING, new calls are refused (UNAVAILABLE) while those in flight run
  // on for up to `grace_seconds`; then the ones left are stopped and the gRPC server shut
  // down. Blocks until then; a second call does nothing.
  void Drain(double grace_seconds);
  // Blocks until the gRPC server has shut down (after Drain).
  void Wait();

 private:
  explicit GraspdServer(GraspdServerOptions options);
  absl::Status Listen();
  void StopEverything();

  GraspdServerOptions options_;
  int port_ = 0;
  std::unique_ptr<BearerTokenAuth> auth_;
  std::unique_ptr<WorkerPool> pool_;
  std::unique_ptr<RedisBlobStore> redis_;  // outlives the caches in front of it
  std::unique_ptr<MeshStore> meshes_;
  std::unique_ptr<HierarchyCache> hierarchies_;
  std::unique_ptr<GraspPlannerService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<grpc::Server> health_server_;
  std::unique_ptr<MetricsHttpServer> metrics_;
  absl::Notification stop_stats_log_;
  std::thread stats_log_thread_;

  absl::Mutex drain_mu_;  // serialises Drain
  bool drained_ ABSL_GUARDED_BY(drain_mu_) = false;
};

}  // namespace graspd::server
