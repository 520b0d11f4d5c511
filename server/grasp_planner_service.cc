#include "server/grasp_planner_service.h"

#include <cstdio>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "server/rpc/service_context.h"

namespace graspd::server {

GraspPlannerService::GraspPlannerService(MeshStore* meshes, HierarchyCache* hierarchies,
                                         WorkerPool* pool, GraspPlannerServiceOptions options)
    : meshes_(meshes), hierarchies_(hierarchies), pool_(pool), options_(std::move(options)) {
  if (!options_.log) {
    // One fwrite per line: stdio locks the stream for it, so lines of concurrent requests
    // never interleave (`std::cerr << line << std::endl` is two writes and can).
    options_.log = [](absl::string_view line) {
      const std::string text = absl::StrCat(line, "\n");
      std::fwrite(text.data(), 1, text.size(), stderr);
      std::fflush(stderr);
    };
  }
  context_ = std::make_unique<ServiceContext>(ServiceContext{.meshes = *meshes_,
                                                             .hierarchies = *hierarchies_,
                                                             .pool = *pool_,
                                                             .options = options_,
                                                             .drain = drain_,
                                                             .stats = stats_,
                                                             .hierarchy_keys = hierarchy_keys_});
}

GraspPlannerService::~GraspPlannerService() = default;

grpc::ServerReadReactor<v1::UploadMeshRequest>* GraspPlannerService::UploadMesh(
    grpc::CallbackServerContext* context, v1::UploadMeshResponse* response) {
  return NewUploadMeshReactor(*context_, context, response);
}

grpc::ServerWriteReactor<v1::PlanResponse>* GraspPlannerService::Plan(
    grpc::CallbackServerContext* context, const v1::PlanRequest* request) {
  return NewPlanReactor(*context_, context, *request);
}

grpc::ServerUnaryReactor* GraspPlannerService::EvaluateGrasp(
    grpc::CallbackServerContext* context, const v1::EvaluateGraspRequest* request,
    v1::EvaluateGraspResponse* response) {
  return NewEvaluateGraspReactor(*context_, context, request, response);
}

grpc::ServerUnaryReactor* GraspPlannerService::GetMesh(grpc::CallbackServerContext* context,
                                                       const v1::GetMeshRequest* request,
                                                       v1::GetMeshResponse* response) {
  return NewGetMeshReactor(*context_, context, request, response);
}

grpc::ServerUnaryReactor* GraspPlannerService::GetServerStats(
    grpc::CallbackServerContext* context, const v1::GetServerStatsRequest* /*request*/,
    v1::GetServerStatsResponse* response) {
  return NewGetServerStatsReactor(*context_, context, response);
}

void GraspPlannerService::CollectStats(v1::GetServerStatsResponse* out) const {
  graspd::server::CollectStats(*context_, out);
}

}  // namespace graspd::server
