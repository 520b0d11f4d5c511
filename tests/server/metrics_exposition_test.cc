// RenderPrometheusMetrics: a filled GetServerStatsResponse as Prometheus text, read back with a
// strict parser (tests/server/prometheus_text.h): every family has HELP and TYPE, histograms
// are in seconds with cumulative buckets ending in +Inf = _count, label values are escaped.
#include "server/metrics_exposition.h"

#include <cmath>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/server/prometheus_text.h"

namespace graspd::server {
namespace {

using ::graspd::server::testing::ParsePrometheusText;
using ::graspd::server::testing::PrometheusText;
using ::testing::HasSubstr;

// Bounds 1, 10, 100 ms and counts per bucket 2, 0, 3, 1 (the last above 100 ms).
void FillHistogram(v1::DurationHistogram* h, double sum_ms) {
  for (double bound : {1.0, 10.0, 100.0}) h->add_upper_bounds_ms(bound);
  for (int64_t n : {2, 0, 3, 1}) h->add_bucket_counts(n);
  h->set_count(6);
  h->set_sum_ms(sum_ms);
}

v1::GetServerStatsResponse FilledStats() {
  v1::GetServerStatsResponse stats;
  stats.set_uptime_seconds(12.5);
  auto add_request = [&](const char* rpc, const char* code, int64_t n) {
    v1::RequestCount* c = stats.add_requests();
    c->set_rpc(rpc);
    c->set_code(code);
    c->set_count(n);
  };
  add_request("Plan", "OK", 7);
  add_request("Plan", "NOT_FOUND", 2);
  add_request("UploadMesh", "OK", 1);
  v1::RpcLatency* latency = stats.add_request_latency();
  latency->set_rpc("Plan");
  FillHistogram(latency->mutable_latency_ms(), 250.0);
  stats.set_in_flight_calls(3);
  stats.mutable_worker_pool()->set_threads(4);
  stats.mutable_worker_pool()->set_active(2);
  stats.mutable_worker_pool()->set_queue_depth(5);
  stats.mutable_worker_pool()->set_queue_capacity(16);
  stats.mutable_worker_pool()->set_completed(40);
  stats.mutable_worker_pool()->set_rejected(1);
  v1::CacheTierStats* meshes = stats.add_cache_tiers();
  meshes->set_name("mesh_store");
  meshes->set_hits(10);
  meshes->set_misses(4);
  meshes->set_evictions(1);
  meshes->set_entries(3);
  meshes->set_bytes_used(1 << 20);
  meshes->set_capacity_bytes(int64_t{256} << 20);
  v1::CacheTierStats* hierarchies = stats.add_cache_tiers();
  hierarchies->set_name("hierarchy_cache");
  hierarchies->set_hits(6);
  FillHistogram(stats.mutable_plan_queue_ms(), 1.5);
  FillHistogram(stats.mutable_plan_build_ms(), 120.0);
  FillHistogram(stats.mutable_plan_solve_ms(), 3000.0);
  stats.set_rss_bytes(int64_t{64} << 20);
  stats.set_mesh_bytes_received(4242);
  return stats;
}

TEST(MetricsExpositionTest, EveryFamilyParsesWithHelpAndTypeAndTheNumbersOfTheStats) {
  const std::string body = RenderPrometheusMetrics(FilledStats());
  absl::StatusOr<PrometheusText> text = ParsePrometheusText(body);
  ASSERT_TRUE(text.ok()) << text.status() << "\n" << body;
  for (const auto& [name, family] : text->families) {
    EXPECT_TRUE(name.rfind("graspd_", 0) == 0) << name;
  }
  EXPECT_EQ(text->families.at("graspd_requests_total").type, "counter");
  EXPECT_EQ(text->Value("graspd_requests_total", {{"rpc", "Plan"}, {"code", "OK"}}), 7);
  EXPECT_EQ(text->Value("graspd_requests_total", {{"rpc", "Plan"}, {"code", "NOT_FOUND"}}), 2);
  EXPECT_EQ(text->Value("graspd_requests_total", {{"rpc", "UploadMesh"}, {"code", "OK"}}), 1);
  EXPECT_EQ(text->Value("graspd_uptime_seconds"), 12.5);
  EXPECT_EQ(text->families.at("graspd_calls_in_flight").type, "gauge");
  EXPECT_EQ(text->Value("graspd_calls_in_flight"), 3);
  EXPECT_EQ(text->Value("graspd_workers"), 4);
  EXPECT_EQ(text->Value("graspd_workers_busy"), 2);
  EXPECT_EQ(text->Value("graspd_queue_depth"), 5);
  EXPECT_EQ(text->Value("graspd_queue_capacity"), 16);
  EXPECT_EQ(text->Value("graspd_worker_tasks_completed_total"), 40);
  EXPECT_EQ(text->Value("graspd_worker_tasks_rejected_total"), 1);
  EXPECT_EQ(text->Value("graspd_cache_hits_total", {{"tier", "mesh_store"}}), 10);
  EXPECT_EQ(text->Value("graspd_cache_hits_total", {{"tier", "hierarchy_cache"}}), 6);
  EXPECT_EQ(text->Value("graspd_cache_misses_total", {{"tier", "mesh_store"}}), 4);
  EXPECT_EQ(text->Value("graspd_cache_evictions_total", {{"tier", "mesh_store"}}), 1);
  EXPECT_EQ(text->Value("graspd_cache_entries", {{"tier", "mesh_store"}}), 3);
  EXPECT_EQ(text->Value("graspd_cache_bytes", {{"tier", "mesh_store"}}), 1 << 20);
  EXPECT_EQ(text->Value("graspd_cache_capacity_bytes", {{"tier", "mesh_store"}}),
            static_cast<double>(int64_t{256} << 20));
  EXPECT_EQ(text->Value("graspd_mesh_bytes_received_total"), 4242);
  EXPECT_EQ(text->Value("graspd_process_resident_memory_bytes"),
            static_cast<double>(int64_t{64} << 20));
  for (const char* name :
       {"graspd_uptime_seconds", "graspd_requests_total", "graspd_request_duration_seconds",
        "graspd_plan_queue_seconds", "graspd_plan_build_seconds", "graspd_plan_solve_seconds",
        "graspd_calls_in_flight", "graspd_workers", "graspd_workers_busy", "graspd_queue_depth",
        "graspd_cache_hits_total", "graspd_cache_misses_total", "graspd_cache_evictions_total",
        "graspd_cache_entries", "graspd_cache_bytes", "graspd_mesh_bytes_received_total",
        "graspd_process_resident_memory_bytes"}) {
    EXPECT_EQ(text->families.count(name), 1u) << name;
  }
}

TEST(MetricsExpositionTest, MillisecondHistogramsBecomeCumulativeSecondsBuckets) {
  const std::string body = RenderPrometheusMetrics(FilledStats());
  absl::StatusOr<PrometheusText> text = ParsePrometheusText(body);
  ASSERT_TRUE(text.ok()) << text.status() << "\n" << body;
  for (const char* family :
       {"graspd_plan_queue_seconds", "graspd_plan_build_seconds", "graspd_plan_solve_seconds"}) {
    const std::string name = family;
    EXPECT_EQ(text->families.at(name).type, "histogram");
    EXPECT_EQ(text->Value(name + "_bucket", {{"le", "0.001"}}), 2) << name;
    EXPECT_EQ(text->Value(name + "_bucket", {{"le", "0.01"}}), 2) << name;
    EXPECT_EQ(text->Value(name + "_bucket", {{"le", "0.1"}}), 5) << name;
    EXPECT_EQ(text->Value(name + "_bucket", {{"le", "+Inf"}}), 6) << name;
    EXPECT_EQ(text->Value(name + "_count"), 6) << name;
  }
  EXPECT_DOUBLE_EQ(text->Value("graspd_plan_queue_seconds_sum"), 0.0015);
  EXPECT_DOUBLE_EQ(text->Value("graspd_plan_build_seconds_sum"), 0.12);
  EXPECT_DOUBLE_EQ(text->Value("graspd_plan_solve_seconds_sum"), 3.0);
  EXPECT_EQ(text->Value("graspd_request_duration_seconds_bucket", {{"rpc", "Plan"}, {"le", "0.1"}}),
            5);
  EXPECT_EQ(text->Value("graspd_request_duration_seconds_count", {{"rpc", "Plan"}}), 6);
  EXPECT_DOUBLE_EQ(text->Value("graspd_request_duration_seconds_sum", {{"rpc", "Plan"}}), 0.25);
  // The exact spelling of one bucket line.
  EXPECT_THAT(body, HasSubstr("\ngraspd_plan_solve_seconds_bucket{le=\"0.1\"} 5\n"));
}

TEST(MetricsExpositionTest, EmptyStatsStillDeclareEveryFamily) {
  const v1::GetServerStatsResponse empty;
  const std::string body = RenderPrometheusMetrics(empty);
  absl::StatusOr<PrometheusText> text = ParsePrometheusText(body);
  ASSERT_TRUE(text.ok()) << text.status() << "\n" << body;
  EXPECT_EQ(text->families.at("graspd_requests_total").samples.size(), 0u);
  // A histogram without buckets still has its +Inf bucket, _sum and _count.
  EXPECT_EQ(text->Find("graspd_plan_solve_seconds_bucket", {{"le", "+Inf"}}), 0.0);
  EXPECT_EQ(text->Find("graspd_plan_solve_seconds_count"), 0.0);
}

TEST(MetricsExpositionTest, LabelValuesAreEscaped) {
  EXPECT_EQ(EscapeLabelValue(R"(a"b\c)"), R"(a\"b\\c)");
  EXPECT_EQ(EscapeLabelValue("line\nbreak"), "line\\nbreak");
  EXPECT_EQ(EscapeLabelValue("plain_tier"), "plain_tier");

  v1::GetServerStatsResponse stats;
  v1::CacheTierStats* tier = stats.add_cache_tiers();
  const std::string odd = "odd \"tier\"\\\nname";
  tier->set_name(odd);
  tier->set_hits(9);
  v1::RequestCount* count = stats.add_requests();
  count->set_rpc("We}ird,rpc=\"x\"");
  count->set_code("OK");
  count->set_count(1);
  const std::string body = RenderPrometheusMetrics(stats);
  EXPECT_THAT(body, HasSubstr("graspd_cache_hits_total{tier=\"odd \\\"tier\\\"\\\\\\nname\"} 9\n"));
  absl::StatusOr<PrometheusText> text = ParsePrometheusText(body);
  ASSERT_TRUE(text.ok()) << text.status() << "\n" << body;
  EXPECT_EQ(text->Value("graspd_cache_hits_total", {{"tier", odd}}), 9);
  EXPECT_EQ(text->Value("graspd_requests_total", {{"rpc", "We}ird,rpc=\"x\""}, {"code", "OK"}}), 1);
}

TEST(MetricsExpositionTest, SampleValuesRoundTripAndSpellSpecialValues) {
  EXPECT_EQ(FormatSampleValue(0.001), "0.001");
  EXPECT_EQ(FormatSampleValue(300), "300");
  EXPECT_EQ(FormatSampleValue(12345.678901), "12345.678901");
  EXPECT_EQ(FormatSampleValue(HUGE_VAL), "+Inf");
  EXPECT_EQ(FormatSampleValue(-HUGE_VAL), "-Inf");
  EXPECT_EQ(FormatSampleValue(std::nan("")), "NaN");
  const double third = 1.0 / 3.0;
  EXPECT_EQ(std::stod(FormatSampleValue(third)), third);
}

// The parser itself refuses what the format forbids (so the tests above prove something).
TEST(MetricsExpositionTest, TheTestParserRefusesMalformedText) {
  const char* bad[] = {
      "x_total 1\n",                                          // no HELP/TYPE
      "# HELP x_total h\n# TYPE x_total counter\nx_total\n",  // no value
      "# HELP x h\n# TYPE x gauge\nx{a=b} 1\n",               // unquoted label
      "# HELP x h\n# TYPE x gauge\nx{a=\"\\q\"} 1\n",         // bad escape
      "# HELP x h\n# TYPE x counter\nx 1\n",                  // counter without _total
      "# HELP h h\n# TYPE h histogram\nh_bucket{le=\"1\"} 2\nh_bucket{le=\"+Inf\"} 1\n"
      "h_sum 1\nh_count 1\n",  // not cumulative
      "# HELP h h\n# TYPE h histogram\nh_bucket{le=\"1\"} 1\nh_sum 1\nh_count 1\n",  // no +Inf
      "# HELP h h\n# TYPE h histogram\nh_bucket{le=\"+Inf\"} 2\nh_sum 1\nh_count 1\n",
  };
  for (const char* text : bad) EXPECT_FALSE(ParsePrometheusText(text).ok()) << text;
  EXPECT_TRUE(ParsePrometheusText("# HELP x h\n# TYPE x gauge\nx{a=\"\\\"\"} 1\n").ok());
}

}  // namespace
}  // namespace graspd::server
