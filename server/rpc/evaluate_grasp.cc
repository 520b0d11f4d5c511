// EvaluateGrasp: the contacts are checked and scored on a pool worker (a face grasp may need
// its mesh fetched from the shared store) by server/evaluate_pipeline.h.
#include <utility>

#include "absl/status/status.h"
#include "server/evaluate_pipeline.h"
#include "server/rpc/service_context.h"

namespace graspd::server {

grpc::ServerUnaryReactor* NewEvaluateGraspReactor(ServiceContext& service,
                                                  grpc::CallbackServerContext* context,
                                                  const v1::EvaluateGraspRequest* request,
                                                  v1::EvaluateGraspResponse* response) {
  auto* reactor = new UnaryReactor(service.drain);
  const ServiceClock::time_point start = ServiceClock::now();
  RequestLog log{.rpc = "EvaluateGrasp", .request_id = TakeRequestId(*context)};
  if (const grpc::Status auth = Authenticate(service, *context); !auth.ok()) {
    LogRequest(service, std::move(log), auth, start);
    reactor->Finish(auth);
    return reactor;
  }
  if (!reactor->admitted()) {
    const grpc::Status draining = ToGrpcStatus(DrainingStatus());
    LogRequest(service, std::move(log), draining, start);
    reactor->Finish(draining);
    return reactor;
  }
  const absl::Status submitted =
      service.pool.TrySubmit([&service, reactor, request, response, start, log] {
        RequestLog entry = log;
        const grpc::Status status =
            ToGrpcStatus(EvaluateGrasp(service.meshes, *request, response, &entry));
        LogRequest(service, std::move(entry), status, start);
        WorkerPool::ReleaseCurrentWorker();
        reactor->Finish(status);
      });
  if (!submitted.ok()) {
    LogRequest(service, std::move(log), ToGrpcStatus(submitted), start);
    reactor->Finish(ToGrpcStatus(submitted));
  }
  return reactor;
}

}  // namespace graspd::server
