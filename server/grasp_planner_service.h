// The gRPC shell of graspd: the graspd.v1.GraspPlanner service on the callback API. Every call
// that does real work (loading a mesh, building a hierarchy, solving, scoring) runs on the
// service's own bounded WorkerPool, never on a gRPC thread; a full pool answers
// RESOURCE_EXHAUSTED at once. Plan streams keep one write in flight and a bounded queue of
// LevelUpdates: a slow reader blocks the solver (backpressure) instead of buffering without
// bound. Client cancellation and deadlines stop the solver through a StopToken. Every call
// gets a request id (the client's x-request-id metadata if sane, else a new one), sent back as
// x-request-id metadata and logged with the call's one line (server/request_log.h). Each
// RPC's reactor is in server/rpc/; the work they hand to the pool, in plan_pipeline.h and
// evaluate_pipeline.h.
//
//   MeshStore meshes;
//   HierarchyCache hierarchies(512 << 20);
//   WorkerPool pool({.threads = 4, .queue_capacity = 16});
//   GraspPlannerService service(&meshes, &hierarchies, &pool, {});
//   grpc::ServerBuilder builder;
//   builder.RegisterService(&service);
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>

#include "absl/strings/string_view.h"
#include "graspd/v1/graspd.grpc.pb.h"
#include "server/drain_gate.h"
#include "server/hierarchy_cache.h"
#include "server/hierarchy_keys.h"
#include "server/mesh_store.h"
#include "server/security.h"
#include "server/server_stats.h"
#include "server/worker_pool.h"

namespace graspd::server {

struct ServiceContext;  // server/rpc/service_context.h, internal

struct GraspPlannerServiceOptions {
  size_t max_upload_bytes = size_t{64} << 20;  // UploadMesh: larger uploads are refused
  size_t max_inline_bytes = size_t{4} << 20;   // PlanRequest.inline_mesh.data
  int max_restarts = 10'000;                   // PlanRequest.restarts
  // Plan streams never make the solver wait for the network: beyond this many queued
  // messages, an update replaces the queued one of its run (the newest per run is kept).
  size_t stream_queue = 64;
  // One line per finished request (FormatRequestLog). Default: stderr.
  std::function<void(absl::string_view)> log;
  // Adds the stats of tiers the service does not own (the shared Redis store) to
  // GetServerStats. Default: none.
  std::function<void(v1::GetServerStatsResponse*)> extra_stats;
  // If set (it must outlive the service), every GraspPlanner call must carry
  // "authorization: Bearer <token>" with one of its tokens, else it ends UNAUTHENTICATED
  // (logged without the token). Health and reflection are other services: never checked.
  const BearerTokenAuth* auth = nullptr;
};

// Thread-safe. `meshes`, `hierarchies` and `pool` must outlive the service, and the pool must
// be shut down (after the gRPC server) before they are destroyed.
class GraspPlannerService final : public v1::GraspPlanner::CallbackService {
 public:
  GraspPlannerService(MeshStore* meshes, HierarchyCache* hierarchies, WorkerPool* pool,
                      GraspPlannerServiceOptions options);
  ~GraspPlannerService() override;

  grpc::ServerReadReactor<v1::UploadMeshRequest>* UploadMesh(
      grpc::CallbackServerContext* context, v1::UploadMeshResponse* response) override;
  grpc::ServerWriteReactor<v1::PlanResponse>* Plan(grpc::CallbackServerContext* context,
                                                   const v1::PlanRequest* request) override;
  grpc::ServerUnaryReactor* EvaluateGrasp(grpc::CallbackServerContext* context,
                                          const v1::EvaluateGraspRequest* request,
                                          v1::EvaluateGraspResponse* response) override;
  grpc::ServerUnaryReactor* GetMesh(grpc::CallbackServerContext* context,
                                    const v1::GetMeshRequest* request,
                                    v1::GetMeshResponse* response) override;
  grpc::ServerUnaryReactor* GetServerStats(grpc::CallbackServerContext* context,
                                           const v1::GetServerStatsRequest* request,
                                           v1::GetServerStatsResponse* response) override;

  // Every GraspPlanner call holds a ticket of this gate; once it drains, new calls are
  // UNAVAILABLE. The server's shutdown drains it (GraspdServer::Drain).
  DrainGate& drain() { return drain_; }
  // Everything GetServerStats reports, now (also for the periodic stats log line and
  // /metrics).
  void CollectStats(v1::GetServerStatsResponse* out) const;

 private:
  MeshStore* meshes_;
  HierarchyCache* hierarchies_;
  WorkerPool* pool_;
  GraspPlannerServiceOptions options_;
  DrainGate drain_;
  ServerStats stats_;  // thread-safe counters
  HierarchyKeys hierarchy_keys_;
  // What the reactors get (server/rpc/service_context.h): refers to the members above.
  std::unique_ptr<ServiceContext> context_;
};

}  // namespace graspd::server
