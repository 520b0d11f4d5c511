// A C++ client of the graspd service (graspd.v1.GraspPlanner): upload meshes, plan grasps with
// the per-level updates as they stream in, score grasps, describe meshes, check health.
//
//   graspd::client::GraspdClient client("127.0.0.1:50051");
//   ASSIGN_OR_RETURN(MeshSource mesh, MeshSource::FromFile("bunny.obj"));
//   v1::PlanRequest request;
//   request.mutable_parameters()->set_reach_bound(0.133);
//   ASSIGN_OR_RETURN(PlanOutcome plan,
//                    client.Plan(mesh, request, [](const v1::LevelUpdate& u) { ... }));
//   plan.result.best();  // level-0 grasp; plan.uploaded says whether the mesh had to be sent
//
// The server is stateless, so any mesh may be gone (evicted, or another replica): Plan and
// Evaluate name the mesh by its SHA-256 and, when the server answers NOT_FOUND, upload it and
// retry once by themselves. Errors come back as absl::Status with the server's status code and
// message (which says what to fix). Thread-safe: calls may run concurrently on one client.
//
// A server with TLS and/or a bearer token (graspd --tls_cert_file, --auth_token_file):
//
//   ASSIGN_OR_RETURN(auto channel, CreateChannel(address, {.ca_file = "ca.pem"}));
//   ASSIGN_OR_RETURN(std::string token, ReadTokenFile("token"));
//   GraspdClient client(channel, address, {.auth_token = token});
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "client/graspd_client/mesh_source.h"
#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/channel.h"

namespace graspd::client {

struct ClientOptions {
  // Deadline of every call (a Plan's covers its whole stream).
  std::chrono::milliseconds timeout = std::chrono::minutes(10);
  // Upload chunk size: well under gRPC's default 4 MiB message limit.
  size_t chunk_bytes = size_t{256} << 10;
  // Sent as "authorization: Bearer <token>" metadata on every call (empty: none). Over a
  // plaintext channel it travels unencrypted.
  std::string auth_token;
};

// How a channel reaches the server: plaintext by default, TLS when `tls` is set or any file
// is given.
struct ChannelSecurity {
  bool tls = false;
  std::string ca_file;    // PEM CA certificate(s) to trust; empty: the system's roots
  std::string cert_file;  // PEM client certificate chain (mutual TLS), with key_file
  std::string key_file;   // PEM private key of cert_file
  bool enabled() const { return tls || !ca_file.empty() || !cert_file.empty(); }
};

// A channel to "host:port" with `security`; InvalidArgument / FailedPrecondition when a file
// cannot be read, or only one of cert_file and key_file is given.
absl::StatusOr<std::shared_ptr<grpc::Channel>> CreateChannel(const std::string& address,
                                                             const ChannelSecurity& security);

// The token of a token file: its first line that is neither empty nor a '#' comment,
// surrounding whitespace trimmed (the format graspd's --auth_token_file reads).
absl::StatusOr<std::string> ReadTokenFile(const std::string& path);

using LevelUpdateCallback = std::function<void(const v1::LevelUpdate&)>;
using BestUpdateCallback = std::function<void(const v1::BestUpdate&)>;
using BoundUpdateCallback = std::function<void(const v1::BoundUpdate&)>;

struct PlanOutcome {
  v1::PlanResult result;
  std::vector<v1::LevelUpdate> updates;        // every update, in arrival order
  std::vector<v1::BestUpdate> best_updates;    // budget planning: every new best, in order
  std::vector<v1::BoundUpdate> bound_updates;  // request.certify: the bound as it tightened
  bool uploaded = false;                       // the server lacked the mesh: it was uploaded
  double seconds = 0.0;                        // client wall time of the whole call(s)
  std::string request_id;                      // the server's x-request-id, if it sent one
};

class GraspdClient {
 public:
  // An insecure channel to "host:port".
  explicit GraspdClient(const std::string& address, ClientOptions options = {});
  // Any channel (e.g. with TLS credentials); `address` is used in error messages.
  GraspdClient(std::shared_ptr<grpc::Channel> channel, std::string address,
               ClientOptions options = {});

  absl::StatusOr<v1::UploadMeshResponse> Upload(const MeshSource& mesh) const;

  // Plans on `mesh` with `request`'s parameters (its mesh field is replaced by mesh.id()),
  // uploading the mesh and retrying once if the server does not have it. `on_level` (may be
  // null) sees every LevelUpdate as it arrives, on the calling thread, `on_best` every
  // BestUpdate (budget planning) and `on_bound` every BoundUpdate (request.certify set: the
  // certified bound as it tightens; result.optimality then holds the last one).
  absl::StatusOr<PlanOutcome> Plan(const MeshSource& mesh, v1::PlanRequest request,
                                   const LevelUpdateCallback& on_level = nullptr,
                                   const BestUpdateCallback& on_best = nullptr,
                                   const BoundUpdateCallback& on_bound = nullptr) const;
  // Sends `request` as it is (a mesh id or an inline mesh): no upload, no retry.
  absl::StatusOr<PlanOutcome> PlanAsIs(const v1::PlanRequest& request,
                                       const LevelUpdateCallback& on_level = nullptr,
                                       const BestUpdateCallback& on_best = nullptr,
                                       const BoundUpdateCallback& on_bound = nullptr) const;

  // Q, R and theta of the grasp on level-0 `faces` of `mesh` (uploaded if the server lacks it).
  absl::StatusOr<v1::Grasp> Evaluate(const MeshSource& mesh, absl::Span<const int32_t> faces,
                                     const v1::GraspQualityParameters& parameters = {}) const;
  absl::StatusOr<v1::Grasp> Evaluate(const v1::EvaluateGraspRequest& request) const;

  absl::StatusOr<v1::GetMeshResponse> GetMesh(const std::string& mesh_id) const;

  // The server's statistics (GraspPlanner.GetServerStats): request counts, pool, caches,
  // plan time histograms, RSS.
  absl::StatusOr<v1::GetServerStatsResponse> GetServerStats() const;

  // The standard health check of `service` ("" = the whole server): "SERVING", "NOT_SERVING"...
  absl::StatusOr<std::string> Health(const std::string& service = "") const;

  const std::string& address() const { return address_; }

 private:
  void Prepare(grpc::ClientContext* context) const;
  absl::Status FromGrpc(const grpc::Status& status) const;

  std::shared_ptr<grpc::Channel> channel_;
  std::string address_;
  ClientOptions options_;
  std::unique_ptr<v1::GraspPlanner::Stub> stub_;
};

}  // namespace graspd::client
