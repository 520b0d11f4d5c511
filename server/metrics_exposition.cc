#include "server/metrics_exposition.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"

namespace graspd::server {
namespace {

using Labels = std::vector<std::pair<absl::string_view, std::string>>;

// Appends one family at a time: its HELP and TYPE lines, then its samples.
class Exposition {
 public:
  void Family(absl::string_view name, absl::string_view type, absl::string_view help) {
    absl::StrAppend(&text_, "# HELP ", name, " ", help, "\n# TYPE ", name, " ", type, "\n");
  }

  void Sample(absl::string_view name, const Labels& labels, absl::string_view value) {
    text_.append(name.data(), name.size());
    if (!labels.empty()) {
      text_ += '{';
      for (size_t i = 0; i < labels.size(); ++i) {
        absl::StrAppend(&text_, i == 0 ? "" : ",", labels[i].first, "=\"",
                        EscapeLabelValue(labels[i].second), "\"");
      }
      text_ += '}';
    }
    absl::StrAppend(&text_, " ", value, "\n");
  }
  void Sample(absl::string_view name, const Labels& labels, int64_t value) {
    Sample(name, labels, absl::StrCat(value));
  }
  void Sample(absl::string_view name, const Labels& labels, double value) {
    Sample(name, labels, FormatSampleValue(value));
  }

  // One histogram series of `family` (already announced): the millisecond histogram `h` in
  // seconds. Buckets are cumulative; the "+Inf" bucket and _count are the total of the buckets
  // (DurationHistogram.count is that total too).
  void Histogram(absl::string_view family, const Labels& labels, const v1::DurationHistogram& h) {
    const std::string bucket = absl::StrCat(family, "_bucket");
    Labels with_le = labels;
    with_le.emplace_back("le", "");
    int64_t cumulative = 0;
    for (int i = 0; i < h.bucket_counts_size(); ++i) {
      cumulative += h.bucket_counts(i);
      if (i >= h.upper_bounds_ms_size()) continue;  // the overflow bucket: "+Inf" below
      with_le.back().second = FormatSampleValue(h.upper_bounds_ms(i) / 1e3);
      Sample(bucket, with_le, cumulative);
    }
    with_le.back().second = "+Inf";
    Sample(bucket, with_le, cumulative);
    Sample(absl::StrCat(family, "_sum"), labels, h.sum_ms() / 1e3);
    Sample(absl::StrCat(family, "_count"), labels, cumulative);
  }

  std::string Take() && { return std::move(text_); }

 private:
  std::string text_;
};

// The cache tier counters and gauges, one family each, a series per tier.
struct TierMetric {
  absl::string_view name;
  absl::string_view type;
  absl::string_view help;
  int64_t (v1::CacheTierStats::*value)() const;
};

constexpr TierMetric kTierMetrics[] = {
    {"graspd_cache_hits_total", "counter", "Cache look-ups answered from the tier.",
     &v1::CacheTierStats::hits},
    {"graspd_cache_misses_total", "counter", "Cache look-ups the tier could not answer.",
     &v1::CacheTierStats::misses},
    {"graspd_cache_builds_total", "counter",
     "Values the tier built, loaded or (Redis tiers) wrote.", &v1::CacheTierStats::builds},
    {"graspd_cache_joins_total", "counter",
     "Cache misses that waited for a build another request had started.",
     &v1::CacheTierStats::joins},
    {"graspd_cache_build_failures_total", "counter",
     "Builds that failed (Redis tiers: failed Redis calls).", &v1::CacheTierStats::build_failures},
    {"graspd_cache_evictions_total", "counter",
     "Values dropped to make room (Redis tiers: corrupt entries discarded).",
     &v1::CacheTierStats::evictions},
    {"graspd_cache_entries", "gauge", "Values the tier holds now (not tracked for Redis tiers).",
     &v1::CacheTierStats::entries},
    {"graspd_cache_bytes", "gauge",
     "Charged size of the values the tier holds now (not tracked for Redis tiers).",
     &v1::CacheTierStats::bytes_used},
    {"graspd_cache_capacity_bytes", "gauge",
     "The tier's capacity; 0 for Redis tiers and for a tier that keeps nothing.",
     &v1::CacheTierStats::capacity_bytes},
};

}  // namespace

std::string EscapeLabelValue(absl::string_view value) {
  std::string out;
  out.reserve(value.size());
  for (char c : value) {
    switch (c) {
      case '\\':
        out += "\\\\";
        break;
      case '"':
        out += "\\\"";
        break;
      case '\n':
        out += "\\n";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string FormatSampleValue(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "+Inf" : "-Inf";
  char buffer[64];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (result.ec != std::errc()) return absl::StrCat(value);  // cannot happen with 64 chars
  return std::string(buffer, result.ptr);
}

std::string RenderPrometheusMetrics(const v1::GetServerStatsResponse& stats) {
  Exposition out;
  out.Family("graspd_uptime_seconds", "gauge", "Time since the service started.");
  out.Sample("graspd_uptime_seconds", {}, stats.uptime_seconds());

  out.Family("graspd_requests_total", "counter",
             "Finished GraspPlanner requests by RPC and gRPC status code.");
  for (const v1::RequestCount& count : stats.requests()) {
    out.Sample("graspd_requests_total", {{"rpc", count.rpc()}, {"code", count.code()}},
               count.count());
  }
  out.Family("graspd_request_duration_seconds", "histogram",
             "Total time of finished GraspPlanner requests by RPC, any status code.");
  for (const v1::RpcLatency& latency : stats.request_latency()) {
    out.Histogram("graspd_request_duration_seconds", {{"rpc", latency.rpc()}},
                  latency.latency_ms());
  }

  const struct {
    absl::string_view name;
    absl::string_view help;
    const v1::DurationHistogram& histogram;
  } plan_histograms[] = {
      {"graspd_plan_queue_seconds",
       "Time a successful Plan waited for a worker (PlanResult.queue_seconds).",
       stats.plan_queue_ms()},
      {"graspd_plan_build_seconds",
       "Time a successful Plan took to build, fetch or wait for its hierarchy "
       "(PlanResult.build_seconds).",
       stats.plan_build_ms()},
      {"graspd_plan_solve_seconds", "Solve time of a successful Plan (PlanResult.solve_seconds).",
       stats.plan_solve_ms()},
  };
  for (const auto& plan : plan_histograms) {
    out.Family(plan.name, "histogram", plan.help);
    out.Histogram(plan.name, {}, plan.histogram);
  }

  out.Family("graspd_calls_in_flight", "gauge",
             "GraspPlanner calls running now (the scrape is not one).");
  out.Sample("graspd_calls_in_flight", {}, stats.in_flight_calls());
  const v1::WorkerPoolStats& pool = stats.worker_pool();
  out.Family("graspd_workers", "gauge", "Worker threads (--workers).");
  out.Sample("graspd_workers", {}, int64_t{pool.threads()});
  out.Family("graspd_workers_busy", "gauge", "Worker threads running a task now.");
  out.Sample("graspd_workers_busy", {}, int64_t{pool.active()});
  out.Family("graspd_queue_depth", "gauge", "Tasks accepted and waiting for a worker now.");
  out.Sample("graspd_queue_depth", {}, pool.queue_depth());
  out.Family("graspd_queue_capacity", "gauge",
             "Tasks that may wait while every worker is busy (--queue).");
  out.Sample("graspd_queue_capacity", {}, pool.queue_capacity());
  out.Family("graspd_worker_tasks_completed_total", "counter", "Worker pool tasks finished.");
  out.Sample("graspd_worker_tasks_completed_total", {}, pool.completed());
  out.Family("graspd_worker_tasks_rejected_total", "counter",
             "Submissions refused with RESOURCE_EXHAUSTED: every worker busy and the queue full.");
  out.Sample("graspd_worker_tasks_rejected_total", {}, pool.rejected());

  for (const TierMetric& metric : kTierMetrics) {
    out.Family(metric.name, metric.type,
               absl::StrCat(metric.help,
                            " Tiers: mesh_store, hierarchy_cache (with --redis also redis_mesh, "
                            "redis_hierarchy)."));
    for (const v1::CacheTierStats& tier : stats.cache_tiers()) {
      out.Sample(metric.name, {{"tier", tier.name()}}, (tier.*metric.value)());
    }
  }

  out.Family("graspd_mesh_bytes_received_total", "counter",
             "Mesh bytes received: UploadMesh streams read to their end (as sent) and inline "
             "meshes accepted by Plan.");
  out.Sample("graspd_mesh_bytes_received_total", {}, stats.mesh_bytes_received());
  out.Family("graspd_process_resident_memory_bytes", "gauge",
             "Resident set size of the graspd process (VmRSS); 0 if unknown.");
  out.Sample("graspd_process_resident_memory_bytes", {}, stats.rss_bytes());
  return std::move(out).Take();
}

}  // namespace graspd::server
