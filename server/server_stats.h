// The server's own counters behind GraspPlanner.GetServerStats, the periodic stats log line and
// /metrics: finished requests by RPC and status code, request latency histograms by RPC, plan
// queue/build/solve time histograms, and mesh bytes received.
// Everything else the RPC reports (worker pool, cache tiers, calls in flight) is read from its
// owner when asked, and the process's RSS from /proc/self/status.
//
//   ServerStats stats;
//   stats.RecordRequest("Plan", absl::StatusCode::kOk, 0.25);  // where every request finishes
//   stats.RecordMeshBytesReceived(bytes.size());                // an upload / inline mesh
//   stats.RecordPlanTimes(queue_s, build_s, solve_s);          // when a plan's solver is done
//   v1::GetServerStatsResponse out;
//   stats.FillResponse(&out);  // uptime, requests, latencies, histograms, bytes, RSS
//   AddCacheTier("mesh_store", meshes.stats(), &out);
//   log(FormatStatsLine(out));
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "graspd/v1/graspd.pb.h"
#include "server/single_flight_cache.h"
#include "server/worker_pool.h"

namespace graspd::server {

// Fixed histogram bucket bounds, milliseconds (upper bounds, inclusive; one more bucket above).
inline constexpr std::array<double, 16> kDurationBucketBoundsMs = {
    1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000, 30000, 60000, 300000};

// Thread-safe, lock-free: a fixed-bucket histogram of durations.
class DurationHistogram {
 public:
  void Record(double ms);
  void ToProto(v1::DurationHistogram* out) const;

 private:
  std::array<std::atomic<int64_t>, kDurationBucketBoundsMs.size() + 1> buckets_{};
  std::atomic<int64_t> count_{0};
  std::atomic<int64_t> sum_us_{0};  // microseconds, so the sum is an integer atomic
};

// Thread-safe. Recording costs one atomic increment per counter (request counts are a fixed
// table of RPCs x status codes; an RPC name outside the table counts under "other").
class ServerStats {
 public:
  // The RPC names counted individually, in report order.
  static constexpr std::array<absl::string_view, 5> kRpcs = {
      "EvaluateGrasp", "GetMesh", "GetServerStats", "Plan", "UploadMesh"};

  ServerStats() : start_(std::chrono::steady_clock::now()) {}

  // One finished request of `rpc` that took `seconds` in all.
  void RecordRequest(absl::string_view rpc, absl::StatusCode code, double seconds);
  // Mesh bytes received (an UploadMesh stream read to its end, or an inline mesh accepted).
  void RecordMeshBytesReceived(int64_t bytes);
  // One plan whose solver finished successfully.
  void RecordPlanTimes(double queue_seconds, double build_seconds, double solve_seconds);

  double UptimeSeconds() const;
  int64_t RequestCount(absl::string_view rpc, absl::StatusCode code) const;

  // Sets uptime_seconds, requests, request_latency, the three plan histograms,
  // mesh_bytes_received and rss_bytes of `out`.
  void FillResponse(v1::GetServerStatsResponse* out) const;

 private:
  static constexpr int kNumCodes = 17;                  // gRPC status codes 0..16
  static constexpr size_t kNumRpcs = kRpcs.size() + 1;  // + "other"

  const std::chrono::steady_clock::time_point start_;
  std::array<std::array<std::atomic<int64_t>, kNumCodes>, kNumRpcs> requests_{};
  std::array<DurationHistogram, kNumRpcs> latency_ms_;
  std::atomic<int64_t> mesh_bytes_received_{0};
  DurationHistogram queue_ms_;
  DurationHistogram build_ms_;
  DurationHistogram solve_ms_;
};

// The process's resident set size (VmRSS in /proc/self/status), bytes; 0 if unknown.
int64_t ReadRssBytes();

// Appends one cache tier named `name` to `out`.
void AddCacheTier(absl::string_view name, const SingleFlightCacheStats& stats,
                  v1::GetServerStatsResponse* out);
void WorkerPoolStatsToProto(const WorkerPoolStats& stats, v1::WorkerPoolStats* out);

// One log line: "graspd stats uptime_s=... in_flight=... requests=... errors=... plan_ok=...
// queue=depth/capacity rejected=... <tier>_hits=... ... rss_mb=...".
std::string FormatStatsLine(const v1::GetServerStatsResponse& stats);

}  // namespace graspd::server
