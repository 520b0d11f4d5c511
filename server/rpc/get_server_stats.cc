// GetServerStats: the service's counters, now.
#include <utility>

#include "server/rpc/service_context.h"

namespace graspd::server {

// No drain ticket and no worker: the stats stay readable while the server drains, and the
// call is not one of the calls in flight it reports.
grpc::ServerUnaryReactor* NewGetServerStatsReactor(ServiceContext& service,
                                                   grpc::CallbackServerContext* context,
                                                   v1::GetServerStatsResponse* response) {
  auto* reactor = context->DefaultReactor();
  const ServiceClock::time_point start = ServiceClock::now();
  RequestLog log{.rpc = "GetServerStats", .request_id = TakeRequestId(*context)};
  const grpc::Status status = Guarded([&]() -> grpc::Status {
    if (grpc::Status auth = Authenticate(service, *context); !auth.ok()) return auth;
    CollectStats(service, response);
    return grpc::Status::OK;
  });
  LogRequest(service, std::move(log), status, start);
  reactor->Finish(status);
  return reactor;
}

}  // namespace graspd::server
