// The .proto files compiled into graspd::proto, as descriptors, for server reflection.
//
// graspd::proto is a static library: the linker keeps a generated .pb.cc object (and with it
// the file's registration in google::protobuf::DescriptorPool::generated_pool()) only if
// something references it. The server never references grpc/health/v1/health.pb.cc (gRPC's
// built-in health service has its own serializer), so without a reference reflection could not
// describe grpc.health.v1.Health. Calling LinkedFileDescriptors() once, e.g. before building the
// server, keeps every file linked in:
//
//   for (const google::protobuf::FileDescriptor* file : graspd::proto::LinkedFileDescriptors()) {
//     LOG << "serving " << file->name();
//   }
#pragma once

#include <vector>

#include "google/protobuf/descriptor.h"

namespace graspd::proto {

// Every file of this library: "graspd/v1/graspd.proto" and "grpc/health/v1/health.proto".
// Thread-safe; the pointers live as long as the process.
std::vector<const google::protobuf::FileDescriptor*> LinkedFileDescriptors();

}  // namespace graspd::proto
