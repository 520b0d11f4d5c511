// GetMesh: a stored mesh's stats and the hierarchies of it still cached. Answered on the gRPC
// thread: it only reads what is held locally (no load, no fetch, no build).
#include <memory>
#include <utility>

#include "server/proto_conversions.h"
#include "server/rpc/service_context.h"

namespace graspd::server {

grpc::ServerUnaryReactor* NewGetMeshReactor(ServiceContext& service,
                                            grpc::CallbackServerContext* context,
                                            const v1::GetMeshRequest* request,
                                            v1::GetMeshResponse* response) {
  auto* reactor = new UnaryReactor(service.drain);
  const ServiceClock::time_point start = ServiceClock::now();
  RequestLog log{
      .rpc = "GetMesh", .request_id = TakeRequestId(*context), .mesh_id = request->mesh_id()};
  const grpc::Status status = Guarded([&]() -> grpc::Status {
    if (grpc::Status auth = Authenticate(service, *context); !auth.ok()) return auth;
    if (!reactor->admitted()) return ToGrpcStatus(DrainingStatus());
    const absl::Status id_status = CheckMeshId("mesh_id", request->mesh_id());
    if (!id_status.ok()) return ToGrpcStatus(id_status);
    std::shared_ptr<const MeshRecord> record = service.meshes.Get(request->mesh_id());
    if (record == nullptr) return ToGrpcStatus(MeshNotFound(request->mesh_id()));
    response->set_mesh_id(record->id);
    for (const auto& [steps, top_faces] : service.hierarchy_keys.Of(record->id)) {
      HierarchyCache::Ptr hierarchy = service.hierarchies.Peek(
          {.mesh_id = record->id, .coarsening_steps = steps, .top_faces = top_faces});
      if (hierarchy == nullptr) continue;
      v1::HierarchyInfo* info = response->add_hierarchies();
      info->set_coarsening_steps(steps);
      info->set_top_faces(static_cast<int32_t>(top_faces));
      for (int l = 0; l < hierarchy->num_levels(); ++l) {
        info->add_level_faces(hierarchy->level(l).mesh_N.num_faces());
      }
    }
    MeshStatsToProto(*record, response->mutable_stats());
    return grpc::Status::OK;
  });
  LogRequest(service, std::move(log), status, start);
  reactor->Finish(status);
  return reactor;
}

}  // namespace graspd::server
