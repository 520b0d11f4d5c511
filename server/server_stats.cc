#include "server/server_stats.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"

namespace graspd::server {
namespace {

// Canonical gRPC names of status codes 0..16 (absl::StatusCodeToString gives other spellings).
constexpr std::array<absl::string_view, 17> kCodeNames = {
    "OK",        "CANCELLED",      "UNKNOWN",           "INVALID_ARGUMENT",   "DEADLINE_EXCEEDED",
    "NOT_FOUND", "ALREADY_EXISTS", "PERMISSION_DENIED", "RESOURCE_EXHAUSTED", "FAILED_PRECONDITION",
    "ABORTED",   "OUT_OF_RANGE",   "UNIMPLEMENTED",     "INTERNAL",           "UNAVAILABLE",
    "DATA_LOSS", "UNAUTHENTICATED"};

size_t RpcIndex(absl::string_view rpc) {
  for (size_t i = 0; i < ServerStats::kRpcs.size(); ++i) {
    if (ServerStats::kRpcs[i] == rpc) return i;
  }
  return ServerStats::kRpcs.size();
}

}  // namespace

void DurationHistogram::Record(double ms) {
  if (!(ms >= 0.0)) ms = 0.0;  // NaN and negative clock steps count as 0
  const auto it =
      std::lower_bound(kDurationBucketBoundsMs.begin(), kDurationBucketBoundsMs.end(), ms);
  buckets_[static_cast<size_t>(it - kDurationBucketBoundsMs.begin())].fetch_add(
      1, std::memory_order_relaxed);
  count_.fetch_add(1, std::memory_order_relaxed);
  sum_us_.fetch_add(static_cast<int64_t>(std::llround(std::min(ms, 1e12) * 1e3)),
                    std::memory_order_relaxed);
}

void DurationHistogram::ToProto(v1::DurationHistogram* out) const {
  out->Clear();
  for (double bound : kDurationBucketBoundsMs) out->add_upper_bounds_ms(bound);
  int64_t total = 0;
  for (const auto& bucket : buckets_) {
    const int64_t n = bucket.load(std::memory_order_relaxed);
    out->add_bucket_counts(n);
    total += n;
  }
  // The bucket counts are read one by one while others may record: report their sum as the
  // count so that the two always agree.
  out->set_count(total);
  out->set_sum_ms(1e-3 * static_cast<double>(sum_us_.load(std::memory_order_relaxed)));
}

void ServerStats::RecordRequest(absl::string_view rpc, absl::StatusCode code, double seconds) {
  int c = static_cast<int>(code);
  if (c < 0 || c >= kNumCodes) c = static_cast<int>(absl::StatusCode::kUnknown);
  const size_t r = RpcIndex(rpc);
  requests_[r][static_cast<size_t>(c)].fetch_add(1, std::memory_order_relaxed);
  latency_ms_[r].Record(1e3 * seconds);
}

void ServerStats::RecordMeshBytesReceived(int64_t bytes) {
  if (bytes > 0) mesh_bytes_received_.fetch_add(bytes, std::memory_order_relaxed);
}

void ServerStats::RecordPlanTimes(double queue_seconds, double build_seconds,
                                  double solve_seconds) {
  queue_ms_.Record(1e3 * queue_seconds);
  build_ms_.Record(1e3 * build_seconds);
  solve_ms_.Record(1e3 * solve_seconds);
}

double ServerStats::UptimeSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

int64_t ServerStats::RequestCount(absl::string_view rpc, absl::StatusCode code) const {
  const int c = static_cast<int>(code);
  if (c < 0 || c >= kNumCodes) return 0;
  return requests_[RpcIndex(rpc)][static_cast<size_t>(c)].load(std::memory_order_relaxed);
}

void ServerStats::FillResponse(v1::GetServerStatsResponse* out) const {
  out->set_uptime_seconds(UptimeSeconds());
  out->clear_requests();
  out->clear_request_latency();
  for (size_t r = 0; r < kNumRpcs; ++r) {
    const std::string rpc(r < kRpcs.size() ? kRpcs[r] : "other");
    for (int c = 0; c < kNumCodes; ++c) {
      const int64_t n = requests_[r][static_cast<size_t>(c)].load(std::memory_order_relaxed);
      if (n == 0) continue;
      v1::RequestCount* count = out->add_requests();
      count->set_rpc(rpc);
      count->set_code(std::string(kCodeNames[static_cast<size_t>(c)]));
      count->set_count(n);
    }
    v1::RpcLatency latency;
    latency_ms_[r].ToProto(latency.mutable_latency_ms());
    if (latency.latency_ms().count() == 0) continue;
    latency.set_rpc(rpc);
    *out->add_request_latency() = std::move(latency);
  }
  out->set_mesh_bytes_received(mesh_bytes_received_.load(std::memory_order_relaxed));
  queue_ms_.ToProto(out->mutable_plan_queue_ms());
  build_ms_.ToProto(out->mutable_plan_build_ms());
  solve_ms_.ToProto(out->mutable_plan_solve_ms());
  out->set_rss_bytes(ReadRssBytes());
}

int64_t ReadRssBytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    absl::string_view rest = line;
    if (!absl::ConsumePrefix(&rest, "VmRSS:")) continue;
    rest = absl::StripAsciiWhitespace(rest);
    const bool kb = absl::ConsumeSuffix(&rest, "kB");
    rest = absl::StripAsciiWhitespace(rest);
    int64_t value = 0;
    if (!absl::SimpleAtoi(rest, &value)) return 0;
    return kb ? value * 1024 : value;
  }
  return 0;
}

void AddCacheTier(absl::string_view name, const SingleFlightCacheStats& stats,
                  v1::GetServerStatsResponse* out) {
  v1::CacheTierStats* tier = out->add_cache_tiers();
  tier->set_name(std::string(name));
  tier->set_hits(stats.hits);
  tier->set_misses(stats.misses);
  tier->set_builds(stats.builds);
  tier->set_joins(stats.joins);
  tier->set_build_failures(stats.build_failures);
  tier->set_evictions(stats.evictions);
  tier->set_entries(static_cast<int64_t>(stats.entries));
  tier->set_bytes_used(static_cast<int64_t>(stats.bytes));
  tier->set_capacity_bytes(static_cast<int64_t>(stats.capacity_bytes));
}

void WorkerPoolStatsToProto(const WorkerPoolStats& stats, v1::WorkerPoolStats* out) {
  out->set_threads(stats.threads);
  out->set_queue_depth(static_cast<int64_t>(stats.queued));
  out->set_queue_capacity(static_cast<int64_t>(stats.queue_capacity));
  out->set_active(stats.active);
  out->set_completed(stats.completed);
  out->set_rejected(stats.rejected);
}

std::string FormatStatsLine(const v1::GetServerStatsResponse& stats) {
  int64_t requests = 0;
  int64_t errors = 0;
  int64_t plan_ok = 0;
  for (const v1::RequestCount& count : stats.requests()) {
    requests += count.count();
    if (count.code() != "OK") errors += count.count();
    if (count.rpc() == "Plan" && count.code() == "OK") plan_ok += count.count();
  }
  std::string line = absl::StrFormat(
      "graspd stats uptime_s=%.0f in_flight=%d requests=%d errors=%d plan_ok=%d queue=%d/%d "
      "active=%d/%d rejected=%d",
      stats.uptime_seconds(), stats.in_flight_calls(), requests, errors, plan_ok,
      stats.worker_pool().queue_depth(), stats.worker_pool().queue_capacity(),
      stats.worker_pool().active(), stats.worker_pool().threads(), stats.worker_pool().rejected());
  for (const v1::CacheTierStats& tier : stats.cache_tiers()) {
    absl::StrAppendFormat(&line, " %s=%d/%d_hits %s_mb=%.1f", tier.name(), tier.hits(),
                          tier.hits() + tier.misses(), tier.name(),
                          static_cast<double>(tier.bytes_used()) / (1 << 20));
  }
  const auto mean = [](const v1::DurationHistogram& h) {
    return h.count() == 0 ? 0.0 : h.sum_ms() / static_cast<double>(h.count());
  };
  absl::StrAppendFormat(&line, " build_mean_ms=%.1f solve_mean_ms=%.1f rss_mb=%.1f",
                        mean(stats.plan_build_ms()), mean(stats.plan_solve_ms()),
                        static_cast<double>(stats.rss_bytes()) / (1 << 20));
  return line;
}

}  // namespace graspd::server
