// Where `graspctl batch` plans one mesh: in this process (a small cache keeps a hierarchy for
// the next plan of the same mesh) or on graspd servers in turn, retrying what a retry can fix.
#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/graspctl/batch_manifest.h"
#include "client/graspctl/solver_flags.h"
#include "client/graspd_client/graspd_client.h"
#include "nlohmann/json.hpp"

namespace graspd::cli {

// The plan of one mesh, as its row records it.
struct BatchOutcome {
  absl::StatusOr<nlohmann::json> result = absl::UnknownError("not planned");  // plan --json
  std::string mesh_id;  // SHA-256 of the file's bytes; empty if it could not be read
  std::string server;   // "HOST:PORT" of the last attempt, or "in-process"
  int attempts = 0;
  std::string warning;     // what plan prints as "warning: " (no reachable grasp), or empty
  bool abandoned = false;  // stopped (Ctrl-C) while waiting to retry: no row, planned next run
};

// Retries: UNAVAILABLE (no server, a restart, a drain) and RESOURCE_EXHAUSTED (queue full) are
// retried; everything else (INVALID_ARGUMENT, FAILED_PRECONDITION, DEADLINE_EXCEEDED, ...) is
// the mesh's answer.
bool IsRetryable(absl::StatusCode code);
// The wait before retry `retry` (1 = the first): 0.25 s doubling, at most 8 s.
std::chrono::milliseconds RetryBackoff(int retry);

// The bytes and SHA-256 of mesh files, kept for the next row of the same file (a manifest of
// many seeds per mesh): reading and hashing a 2.4 MB mesh costs about as much as a quarter of a
// plan. An entry is used only while the file's size and modification time are unchanged; at
// most `entries` files are kept (the oldest goes first).
class MeshFileCache {
 public:
  explicit MeshFileCache(int entries) : entries_(std::max(1, entries)) {}
  absl::StatusOr<std::shared_ptr<const client::MeshSource>> Read(const std::string& path,
                                                                 v1::MeshFormat format);

 private:
  struct Entry {
    uintmax_t size = 0;
    std::filesystem::file_time_type modified;
    v1::MeshFormat format = v1::MESH_FORMAT_UNSPECIFIED;
    std::shared_ptr<const client::MeshSource> mesh;
  };
  const int entries_;
  std::mutex mutex_;
  std::map<std::string, Entry> files_;
  std::vector<std::string> order_;  // paths, oldest first
};

class BatchPlanner {
 public:
  virtual ~BatchPlanner() = default;
  // Plans `spec` on `mesh`. `stop` is the batch's Ctrl-C flag.
  virtual BatchOutcome Plan(const std::string& mesh, const PlanSpec& spec,
                            const std::atomic<bool>& stop) = 0;
};

// In this process, one plan per calling thread (its restarts run on that thread). Keeps the
// hierarchies of the last `cache_entries` meshes (keyed by mesh id, levels and top faces);
// concurrent plans of one mesh build it once.
class InProcessPlanner final : public BatchPlanner {
 public:
  explicit InProcessPlanner(int cache_entries)
      : cache_entries_(std::max(1, cache_entries)), files_(cache_entries) {}
  BatchOutcome Plan(const std::string& mesh, const PlanSpec& spec,
                    const std::atomic<bool>& stop) override;

 private:
  struct Built {
    absl::StatusOr<MeshHierarchy> hierarchy = absl::UnknownError("not built");
    double build_seconds = 0.0;
  };
  using BuiltFuture = std::shared_future<std::shared_ptr<const Built>>;
  // The hierarchy of `bytes`, built here (`*built_here`) or by an earlier / concurrent plan.
  std::shared_ptr<const Built> Hierarchy(const std::string& key, const std::string& bytes,
                                         MeshFormat format, const PlanSpec& spec, bool* built_here);

  const int cache_entries_;
  std::mutex mutex_;
  std::map<std::string, BuiltFuture> cache_;
  std::vector<std::string> order_;  // keys, oldest first
  MeshFileCache files_;
};

// On `clients` in turn (round robin over calls and retries), each call with the client's
// --timeout; retries up to `max_attempts` per mesh.
class RemotePlanner final : public BatchPlanner {
 public:
  RemotePlanner(std::vector<client::GraspdClient> clients, int max_attempts, int concurrency)
      : clients_(std::move(clients)), max_attempts_(max_attempts), files_(concurrency) {}
  BatchOutcome Plan(const std::string& mesh, const PlanSpec& spec,
                    const std::atomic<bool>& stop) override;

 private:
  // The mesh's stats for the plan's "mesh" object (asked once per mesh id).
  absl::StatusOr<v1::MeshStats> Stats(const client::GraspdClient& client,
                                      const client::MeshSource& mesh);

  std::vector<client::GraspdClient> clients_;
  const int max_attempts_;
  std::atomic<uint64_t> next_{0};
  std::mutex mutex_;
  std::map<std::string, v1::MeshStats> stats_;
  MeshFileCache files_;
};

}  // namespace graspd::cli
