#include "proto/linked_descriptors.h"

#include "graspd/v1/graspd.pb.h"
#include "grpc/health/v1/health.pb.h"

namespace graspd::proto {

std::vector<const google::protobuf::FileDescriptor*> LinkedFileDescriptors() {
  return {graspd::v1::PlanRequest::descriptor()->file(),
          grpc::health::v1::HealthCheckRequest::descriptor()->file()};
}

}  // namespace graspd::proto
