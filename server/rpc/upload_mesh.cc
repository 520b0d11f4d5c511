// UploadMesh: a client stream of metadata, then the file's bytes in chunks, checked against
// the limits as it comes and hashed as it comes (the mesh id, the SHA-256 of the bytes, is ready
// when the stream ends); the mesh is loaded (or found already stored) on a pool worker.
#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/content_hash.h"
#include "server/proto_conversions.h"
#include "server/rpc/service_context.h"

namespace graspd::server {
namespace {

// The most an upload reserves before its bytes arrive; a larger one grows as they come.
constexpr size_t kMaxReservedBytes = size_t{64} << 20;

class UploadReactor final : public grpc::ServerReadReactor<v1::UploadMeshRequest> {
 public:
  UploadReactor(ServiceContext& service, grpc::CallbackServerContext* context,
                v1::UploadMeshResponse* response)
      : service_(service),
        response_(response),
        start_(ServiceClock::now()),
        ticket_(service.drain) {
    log_.rpc = "UploadMesh";
    log_.request_id = TakeRequestId(*context);
    if (const grpc::Status auth = Authenticate(service, *context); !auth.ok()) {
      FinishWith(auth);
      return;
    }
    if (!ticket_.admitted()) {
      FinishWith(ToGrpcStatus(DrainingStatus()));
      return;
    }
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    const grpc::Status status = Guarded([&] { return HandleRead(ok); });
    if (!status.ok()) FinishWith(status);
  }
  void OnCancel() override { stop_.RequestStop(); }
  void OnDone() override { delete this; }

 private:
  // OK: the call continues (a read was started or the work was handed to the pool).
  grpc::Status HandleRead(bool ok) {
    const size_t limit = service_.options.max_upload_bytes;
    if (!ok) return EndOfStream();
    switch (request_.payload_case()) {
      case v1::UploadMeshRequest::kMetadata:
        if (has_metadata_) {
          return {grpc::StatusCode::INVALID_ARGUMENT,
                  "UploadMeshMetadata was sent twice: send it once, as the first message"};
        }
        has_metadata_ = true;
        metadata_ = request_.metadata();
        if (absl::Status format =
                MeshFormatFromProto(metadata_.format(), metadata_.file_name()).status();
            !format.ok()) {
          return ToGrpcStatus(format);
        }
        if (metadata_.has_total_bytes()) {
          if (metadata_.total_bytes() < 0) {
            return {grpc::StatusCode::INVALID_ARGUMENT,
                    absl::StrCat("total_bytes = ", metadata_.total_bytes(), " is negative")};
          }
          if (static_cast<uint64_t>(metadata_.total_bytes()) > limit) {
            return {grpc::StatusCode::RESOURCE_EXHAUSTED,
                    absl::StrCat("the upload declares ", metadata_.total_bytes(),
                                 " bytes, more than this server's limit of ", limit,
                                 " bytes: send a smaller mesh")};
          }
          // Room for what the client says it sends (at most the limit, checked above, and at
          // most kMaxReservedBytes, whatever limit the server was given): the chunks are
          // appended without reallocating. A stream that ends short of it is refused at its
          // end, as without the reservation.
          bytes_.reserve(
              std::min({static_cast<size_t>(metadata_.total_bytes()), limit, kMaxReservedBytes}));
        }
        break;
      case v1::UploadMeshRequest::kChunk:
        if (!has_metadata_) {
          return {grpc::StatusCode::INVALID_ARGUMENT,
                  "the first UploadMeshRequest must carry metadata, not a chunk"};
        }
        if (bytes_.size() + request_.chunk().size() > limit) {
          return {grpc::StatusCode::RESOURCE_EXHAUSTED,
                  absl::StrCat("the upload is larger than this server's limit of ", limit,
                               " bytes: send a smaller mesh")};
        }
        bytes_.append(request_.chunk());
        hasher_.Update(request_.chunk());
        break;
      default:
        return {grpc::StatusCode::INVALID_ARGUMENT,
                "an UploadMeshRequest carried neither metadata nor a chunk"};
    }
    StartRead(&request_);
    return grpc::Status::OK;
  }

  grpc::Status EndOfStream() {
    if (stop_.StopRequested()) return {grpc::StatusCode::CANCELLED, "cancelled by the client"};
    if (!has_metadata_) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "the upload stream was empty: send UploadMeshMetadata, then the file's bytes"};
    }
    if (metadata_.has_total_bytes() &&
        static_cast<uint64_t>(metadata_.total_bytes()) != bytes_.size()) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              absl::StrCat("the upload declared ", metadata_.total_bytes(), " bytes but sent ",
                           bytes_.size())};
    }
    service_.stats.RecordMeshBytesReceived(static_cast<int64_t>(bytes_.size()));
    const absl::Status submitted = service_.pool.TrySubmit([this] { Work(); });
    return ToGrpcStatus(submitted);
  }

  // On a pool worker. The reactor lives until Finish (its last action) has been called.
  void Work() {
    const grpc::Status status = Guarded([&]() -> grpc::Status {
      absl::StatusOr<MeshFormat> format =
          MeshFormatFromProto(metadata_.format(), metadata_.file_name());
      if (!format.ok()) return ToGrpcStatus(format.status());
      absl::StatusOr<MeshPutResult> put =
          service_.meshes.PutHashed(std::move(hasher_).HexDigest(), bytes_, *format, &stop_);
      if (!put.ok()) return ToGrpcStatus(put.status());
      const MeshRecord& record = *put->record;
      log_.mesh_id = record.id;
      response_->set_mesh_id(record.id);
      response_->set_already_present(put->already_present);
      MeshStatsToProto(record, response_->mutable_stats());
      already_present_ = put->already_present;
      load_ = std::string(SourceName(put->source));
      return grpc::Status::OK;
    });
    FinishWith(status);
  }

  void FinishWith(const grpc::Status& status) {
    log_.fields = {{"bytes", absl::StrCat(bytes_.size())},
                   {"already_present", already_present_ ? "1" : "0"},
                   {"load", load_}};
    if (!metadata_.file_name().empty()) log_.fields.emplace_back("file", metadata_.file_name());
    LogRequest(service_, std::move(log_), status, start_);
    WorkerPool::ReleaseCurrentWorker();  // on a worker (Work) the answer is all that is left
    Finish(status);
  }

  ServiceContext& service_;
  v1::UploadMeshResponse* const response_;
  const ServiceClock::time_point start_;
  CallTicket ticket_;
  StopToken stop_;
  v1::UploadMeshRequest request_;
  bool has_metadata_ = false;
  v1::UploadMeshMetadata metadata_;
  std::string bytes_;
  Sha256Hasher hasher_;  // of bytes_, chunk by chunk
  RequestLog log_;
  bool already_present_ = false;
  std::string load_ = "-";  // built / joined / cached once the mesh store answered
};

}  // namespace

grpc::ServerReadReactor<v1::UploadMeshRequest>* NewUploadMeshReactor(
    ServiceContext& service, grpc::CallbackServerContext* context,
    v1::UploadMeshResponse* response) {
  return new UploadReactor(service, context, response);
}

}  // namespace graspd::server
