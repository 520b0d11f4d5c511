#include "client/graspd_client/graspd_client.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"

namespace graspd::client {
namespace {

using Clock = std::chrono::steady_clock;

constexpr char kRequestIdKey[] = "x-request-id";

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The server's x-request-id, from the initial or else the trailing metadata.
std::string RequestId(const grpc::ClientContext& context) {
  for (const auto* metadata :
       {&context.GetServerInitialMetadata(), &context.GetServerTrailingMetadata()}) {
    auto it = metadata->find(kRequestIdKey);
    if (it != metadata->end()) return std::string(it->second.data(), it->second.size());
  }
  return "";
}

absl::StatusOr<std::string> ReadFile(const std::string& what, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::FailedPreconditionError(absl::StrCat("cannot read ", what, " ", path));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// gRPC's default reconnect backoff grows to 120 s: a client whose server restarted (a rolling
// update, a crash) would wait long after it is back. A planning client talks to a server on its
// own network, so it retries the connection within 2 s.
grpc::ChannelArguments ReconnectingChannelArguments() {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 250);
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 250);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 2000);
  return args;
}

}  // namespace

absl::StatusOr<std::shared_ptr<grpc::Channel>> CreateChannel(const std::string& address,
                                                             const ChannelSecurity& security) {
  if (!security.enabled()) {
    if (!security.key_file.empty()) {
      return absl::InvalidArgumentError("a client key needs its certificate (cert_file) too");
    }
    return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(),
                                     ReconnectingChannelArguments());
  }
  if (security.cert_file.empty() != security.key_file.empty()) {
    return absl::InvalidArgumentError(
        "a client certificate and its key go together: give both (mutual TLS) or neither");
  }
  grpc::SslCredentialsOptions options;
  if (!security.ca_file.empty()) {
    absl::StatusOr<std::string> ca = ReadFile("the CA file", security.ca_file);
    if (!ca.ok()) return ca.status();
    options.pem_root_certs = std::move(*ca);
  }
  if (!security.cert_file.empty()) {
    absl::StatusOr<std::string> cert = ReadFile("the client certificate", security.cert_file);
    if (!cert.ok()) return cert.status();
    absl::StatusOr<std::string> key = ReadFile("the client key", security.key_file);
    if (!key.ok()) return key.status();
    options.pem_cert_chain = std::move(*cert);
    options.pem_private_key = std::move(*key);
  }
  return grpc::CreateCustomChannel(address, grpc::SslCredentials(options),
                                   ReconnectingChannelArguments());
}

absl::StatusOr<std::string> ReadTokenFile(const std::string& path) {
  absl::StatusOr<std::string> text = ReadFile("the token file", path);
  if (!text.ok()) return text.status();
  for (absl::string_view line : absl::StrSplit(*text, '\n')) {
    line = absl::StripAsciiWhitespace(line);
    if (!line.empty() && line.front() != '#') return std::string(line);
  }
  return absl::InvalidArgumentError(absl::StrCat("the token file ", path, " holds no token"));
}

GraspdClient::GraspdClient(const std::string& address, ClientOptions options)
    : GraspdClient(grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(),
                                             ReconnectingChannelArguments()),
                   address, options) {}

GraspdClient::GraspdClient(std::shared_ptr<grpc::Channel> channel, std::string address,
                           ClientOptions options)
    : channel_(std::move(channel)),
      address_(std::move(address)),
      options_(options),
      stub_(v1::GraspPlanner::NewStub(channel_)) {
  options_.chunk_bytes = std::max<size_t>(options_.chunk_bytes, 1);
}

void GraspdClient::Prepare(grpc::ClientContext* context) const {
  context->set_deadline(std::chrono::system_clock::now() + options_.timeout);
  if (!options_.auth_token.empty()) {
    context->AddMetadata("authorization", absl::StrCat("Bearer ", options_.auth_token));
  }
}

absl::Status GraspdClient::FromGrpc(const grpc::Status& status) const {
  if (status.ok()) return absl::OkStatus();
  const auto code = static_cast<absl::StatusCode>(status.error_code());
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
      // A failed TLS handshake is UNAVAILABLE too, but retrying does not fix it.
      if (const std::string lower = absl::AsciiStrToLower(status.error_message());
          absl::StrContains(lower, "handshake") || absl::StrContains(lower, "ssl")) {
        return absl::Status(
            code, absl::StrCat("TLS with graspd at ", address_, " failed (", status.error_message(),
                               "): check the CA (the server's issuer), the client certificate "
                               "(if the server wants one), and that the server speaks TLS"));
      }
      return absl::Status(
          code, absl::StrCat("graspd at ", address_, " is unavailable (", status.error_message(),
                             "): is the server running? retry later"));
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return absl::Status(code, absl::StrCat("no answer from graspd at ", address_, " within ",
                                             options_.timeout.count() / 1000.0, " s (",
                                             status.error_message(), ")"));
    default:
      return absl::Status(code, status.error_message());
  }
}

absl::StatusOr<v1::UploadMeshResponse> GraspdClient::Upload(const MeshSource& mesh) const {
  grpc::ClientContext context;
  Prepare(&context);
  v1::UploadMeshResponse response;
  std::unique_ptr<grpc::ClientWriter<v1::UploadMeshRequest>> writer =
      stub_->UploadMesh(&context, &response);
  v1::UploadMeshRequest request;
  v1::UploadMeshMetadata& metadata = *request.mutable_metadata();
  metadata.set_format(mesh.format());
  metadata.set_file_name(mesh.file_name());
  metadata.set_total_bytes(static_cast<int64_t>(mesh.bytes().size()));
  // A failed Write means the server has already answered (e.g. a size limit): Finish says why.
  bool ok = writer->Write(request);
  const std::string& bytes = mesh.bytes();
  for (size_t offset = 0; ok && offset < bytes.size(); offset += options_.chunk_bytes) {
    request.set_chunk(bytes.substr(offset, options_.chunk_bytes));
    ok = writer->Write(request);
  }
  if (ok) writer->WritesDone();
  const grpc::Status status = writer->Finish();
  if (!status.ok()) return FromGrpc(status);
  return response;
}

absl::StatusOr<PlanOutcome> GraspdClient::PlanAsIs(const v1::PlanRequest& request,
                                                   const LevelUpdateCallback& on_level,
                                                   const BestUpdateCallback& on_best,
                                                   const BoundUpdateCallback& on_bound) const {
  const Clock::time_point start = Clock::now();
  grpc::ClientContext context;
  Prepare(&context);
  PlanOutcome outcome;
  bool has_result = false;
  std::unique_ptr<grpc::ClientReader<v1::PlanResponse>> reader = stub_->Plan(&context, request);
  v1::PlanResponse message;
  while (reader->Read(&message)) {
    if (message.has_level_update()) {
      if (on_level) on_level(message.level_update());
      outcome.updates.push_back(std::move(*message.mutable_level_update()));
    } else if (message.has_best_update()) {
      if (on_best) on_best(message.best_update());
      outcome.best_updates.push_back(std::move(*message.mutable_best_update()));
    } else if (message.has_bound_update()) {
      if (on_bound) on_bound(message.bound_update());
      outcome.bound_updates.push_back(std::move(*message.mutable_bound_update()));
    } else if (message.has_result()) {
      outcome.result = std::move(*message.mutable_result());
      has_result = true;
    }
  }
  const grpc::Status status = reader->Finish();
  outcome.request_id = RequestId(context);
  if (!status.ok()) return FromGrpc(status);
  if (!has_result) {
    return absl::InternalError(
        absl::StrCat("graspd at ", address_, " ended the Plan stream without a result"));
  }
  outcome.seconds = SecondsSince(start);
  return outcome;
}

absl::StatusOr<PlanOutcome> GraspdClient::Plan(const MeshSource& mesh, v1::PlanRequest request,
                                               const LevelUpdateCallback& on_level,
                                               const BestUpdateCallback& on_best,
                                               const BoundUpdateCallback& on_bound) const {
  const Clock::time_point start = Clock::now();
  request.set_mesh_id(mesh.id());
  absl::StatusOr<PlanOutcome> outcome = PlanAsIs(request, on_level, on_best, on_bound);
  // NOT_FOUND comes before any update: the server does not hold the mesh (any more).
  if (outcome.status().code() == absl::StatusCode::kNotFound) {
    absl::StatusOr<v1::UploadMeshResponse> uploaded = Upload(mesh);
    if (!uploaded.ok()) return uploaded.status();
    outcome = PlanAsIs(request, on_level, on_best, on_bound);
    if (outcome.ok()) outcome->uploaded = true;
  }
  if (outcome.ok()) outcome->seconds = SecondsSince(start);
  return outcome;
}

absl::StatusOr<v1::Grasp> GraspdClient::Evaluate(const v1::EvaluateGraspRequest& request) const {
  grpc::ClientContext context;
  Prepare(&context);
  v1::EvaluateGraspResponse response;
  const grpc::Status status = stub_->EvaluateGrasp(&context, request, &response);
  if (!status.ok()) return FromGrpc(status);
  return std::move(*response.mutable_grasp());
}

absl::StatusOr<v1::Grasp> GraspdClient::Evaluate(
    const MeshSource& mesh, absl::Span<const int32_t> faces,
    const v1::GraspQualityParameters& parameters) const {
  v1::EvaluateGraspRequest request;
  request.mutable_faces()->set_mesh_id(mesh.id());
  for (int32_t face : faces) request.mutable_faces()->add_faces(face);
  *request.mutable_parameters() = parameters;
  absl::StatusOr<v1::Grasp> grasp = Evaluate(request);
  if (grasp.status().code() == absl::StatusCode::kNotFound) {
    absl::StatusOr<v1::UploadMeshResponse> uploaded = Upload(mesh);
    if (!uploaded.ok()) return uploaded.status();
    grasp = Evaluate(request);
  }
  return grasp;
}

absl::StatusOr<v1::GetMeshResponse> GraspdClient::GetMesh(const std::string& mesh_id) const {
  grpc::ClientContext context;
  Prepare(&context);
  v1::GetMeshRequest request;
  request.set_mesh_id(mesh_id);
  v1::GetMeshResponse response;
  const grpc::Status status = stub_->GetMesh(&context, request, &response);
  if (!status.ok()) return FromGrpc(status);
  return response;
}

absl::StatusOr<v1::GetServerStatsResponse> GraspdClient::GetServerStats() const {
  grpc::ClientContext context;
  Prepare(&context);
  v1::GetServerStatsResponse response;
  const grpc::Status status = stub_->GetServerStats(&context, {}, &response);
  if (!status.ok()) return FromGrpc(status);
  return response;
}

absl::StatusOr<std::string> GraspdClient::Health(const std::string& service) const {
  grpc::ClientContext context;
  Prepare(&context);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status =
      grpc::health::v1::Health::NewStub(channel_)->Check(&context, request, &response);
  if (!status.ok()) return FromGrpc(status);
  return grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status());
}

}  // namespace graspd::client
