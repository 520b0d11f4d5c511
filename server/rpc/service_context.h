// Internal to the gRPC shell (server/rpc/*.cc and grasp_planner_service.cc): what every
// reactor of GraspPlannerService gets, and the helpers all of them use (request id, bearer
// token, request log, status mapping). Not part of graspd's API.
//
//   auto* reactor = new UnaryReactor(context.drain);
//   RequestLog log{.rpc = "GetMesh", .request_id = TakeRequestId(*call)};
//   LogRequest(context, std::move(log), status, start);
#pragma once

#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "server/drain_gate.h"
#include "server/grasp_planner_service.h"
#include "server/hierarchy_cache.h"
#include "server/hierarchy_keys.h"
#include "server/mesh_store.h"
#include "server/plan_pipeline.h"
#include "server/request_log.h"
#include "server/server_stats.h"
#include "server/service_common.h"
#include "server/worker_pool.h"

namespace graspd::server {

// The service's state, as its reactors see it. Owned by the GraspPlannerService, whose
// members it refers to; thread-safe as they are.
struct ServiceContext {
  MeshStore& meshes;
  HierarchyCache& hierarchies;
  WorkerPool& pool;
  const GraspPlannerServiceOptions& options;
  // Every GraspPlanner call holds a ticket of this gate; once it drains, new calls are
  // UNAVAILABLE (GraspPlannerService::drain).
  DrainGate& drain;
  ServerStats& stats;             // request counters and plan time histograms
  HierarchyKeys& hierarchy_keys;  // for GetMesh

  void Log(absl::string_view line) const { options.log(line); }
  PlanServices plan_services() const {
    return {.meshes = meshes,
            .hierarchies = hierarchies,
            .pool = pool,
            .hierarchy_keys = hierarchy_keys,
            .stats = stats,
            .drain = drain};
  }
};

// absl and gRPC status codes are the same numbers; the message is kept.
grpc::Status ToGrpcStatus(const absl::Status& status);

// Logs `entry` as the outcome of a request that started at `start`, and counts it.
void LogRequest(const ServiceContext& service, RequestLog entry, const grpc::Status& status,
                ServiceClock::time_point start);

// The call's request id (the client's x-request-id if sane, else a new one), sent back to the
// client in the initial metadata.
std::string TakeRequestId(grpc::CallbackServerContext& context);

// The bearer-token check of a GraspPlanner call (GraspPlannerServiceOptions::auth), OK when
// the service has none.
grpc::Status Authenticate(const ServiceContext& service,
                          const grpc::CallbackServerContext& context);

// A deadline that the solver can poll (gRPC's is on the system clock).
void CopyDeadline(const grpc::CallbackServerContext& context, StopToken* stop);

// Runs `body` (returning grpc::Status), turning any exception into INTERNAL: no exception may
// reach gRPC.
template <typename Body>
grpc::Status Guarded(Body&& body) {
  grpc::Status status;
  const absl::Status thrown = GuardedStatus([&] {
    status = body();
    return absl::OkStatus();
  });
  return thrown.ok() ? status : ToGrpcStatus(thrown);
}

// The reactor of EvaluateGrasp and GetMesh: the default one plus the call's drain ticket.
class UnaryReactor final : public grpc::ServerUnaryReactor {
 public:
  explicit UnaryReactor(DrainGate& gate) : ticket_(gate) {}
  bool admitted() const { return ticket_.admitted(); }
  void OnDone() override { delete this; }

 private:
  CallTicket ticket_;
};

// Everything GetServerStats reports, now.
void CollectStats(const ServiceContext& service, v1::GetServerStatsResponse* out);

// The reactors, one file each (server/rpc/<rpc>.cc).
grpc::ServerReadReactor<v1::UploadMeshRequest>* NewUploadMeshReactor(
    ServiceContext& service, grpc::CallbackServerContext* context,
    v1::UploadMeshResponse* response);
grpc::ServerWriteReactor<v1::PlanResponse>* NewPlanReactor(ServiceContext& service,
                                                           grpc::CallbackServerContext* context,
                                                           const v1::PlanRequest& request);
grpc::ServerUnaryReactor* NewEvaluateGraspReactor(ServiceContext& service,
                                                  grpc::CallbackServerContext* context,
                                                  const v1::EvaluateGraspRequest* request,
                                                  v1::EvaluateGraspResponse* response);
grpc::ServerUnaryReactor* NewGetMeshReactor(ServiceContext& service,
                                            grpc::CallbackServerContext* context,
                                            const v1::GetMeshRequest* request,
                                            v1::GetMeshResponse* response);
grpc::ServerUnaryReactor* NewGetServerStatsReactor(ServiceContext& service,
                                                   grpc::CallbackServerContext* context,
                                                   v1::GetServerStatsResponse* response);

}  // namespace graspd::server
