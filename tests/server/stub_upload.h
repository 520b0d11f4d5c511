// UploadMesh through a raw stub, as the wire sees it (the integration tests of the service
// need to send what the client library never would, e.g. a wrong total_bytes).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"

namespace graspd::server::testing {

// Uploads `bytes` in 64 KiB chunks within 60 s, declaring `total_bytes` (default: the real
// size) and `format`.
inline grpc::Status UploadThroughStub(v1::GraspPlanner::Stub& stub, const std::string& bytes,
                                      const std::string& file_name,
                                      v1::UploadMeshResponse* response,
                                      std::optional<int64_t> total_bytes = std::nullopt,
                                      v1::MeshFormat format = v1::MESH_FORMAT_UNSPECIFIED) {
  constexpr size_t kChunkBytes = 64 << 10;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  std::unique_ptr<grpc::ClientWriter<v1::UploadMeshRequest>> writer =
      stub.UploadMesh(&context, response);
  v1::UploadMeshRequest request;
  request.mutable_metadata()->set_file_name(file_name);
  request.mutable_metadata()->set_format(format);
  request.mutable_metadata()->set_total_bytes(
      total_bytes.value_or(static_cast<int64_t>(bytes.size())));
  bool ok = writer->Write(request);
  for (size_t offset = 0; ok && offset < bytes.size(); offset += kChunkBytes) {
    request.set_chunk(bytes.substr(offset, kChunkBytes));
    ok = writer->Write(request);
  }
  writer->WritesDone();
  return writer->Finish();
}

}  // namespace graspd::server::testing
