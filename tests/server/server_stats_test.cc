// GraspPlanner.GetServerStats against a real graspd process: request counts by RPC and code
// move exactly as the calls made, plan histograms count every successful plan, caches and the
// pool report what happened, RSS is known, and --stats_log_seconds logs a stats line.
#include "server/server_stats.h"

#include <signal.h>

#include <chrono>
#include <cmath>
#include <map>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "client/graspd_client/graspd_client.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/graspd_process.h"
#include "tests/test_support.h"

namespace graspd::server {
namespace {

using ::graspd::client::GraspdClient;
using ::graspd::client::MeshSource;
using ::graspd::testing::GraspdProcess;

using Counts = std::map<std::pair<std::string, std::string>, int64_t>;

Counts RequestCounts(const v1::GetServerStatsResponse& stats) {
  Counts counts;
  for (const v1::RequestCount& c : stats.requests()) counts[{c.rpc(), c.code()}] = c.count();
  return counts;
}

const v1::CacheTierStats* Tier(const v1::GetServerStatsResponse& stats, absl::string_view name) {
  for (const v1::CacheTierStats& tier : stats.cache_tiers()) {
    if (tier.name() == name) return &tier;
  }
  return nullptr;
}

void ExpectConsistent(const v1::DurationHistogram& h, int64_t count) {
  EXPECT_EQ(h.count(), count);
  ASSERT_EQ(h.bucket_counts_size(), h.upper_bounds_ms_size() + 1);
  int64_t sum = 0;
  for (int64_t n : h.bucket_counts()) sum += n;
  EXPECT_EQ(sum, count);
  for (int i = 1; i < h.upper_bounds_ms_size(); ++i) {
    EXPECT_LT(h.upper_bounds_ms(i - 1), h.upper_bounds_ms(i));
  }
}

// Which bucket `ms` falls in (the server's rule: upper bounds inclusive).
int BucketOf(const v1::DurationHistogram& h, double ms) {
  int i = 0;
  while (i < h.upper_bounds_ms_size() && ms > h.upper_bounds_ms(i)) ++i;
  return i;
}

TEST(ServerStatsTest, CountsMoveExactlyAsTheCallsMade) {
  GraspdProcess server;
  ASSERT_TRUE(server.Start({"--workers", "2", "--queue", "5", "--stats_log_seconds", "1"},
                           /*capture_log=*/true));
  GraspdClient client(server.address());

  absl::StatusOr<v1::GetServerStatsResponse> before = client.GetServerStats();
  ASSERT_TRUE(before.ok()) << before.status();
  EXPECT_TRUE(before->requests().empty());  // this call is counted once it has finished
  EXPECT_GT(before->uptime_seconds(), 0.0);
  EXPECT_GT(before->rss_bytes(), 1 << 20);
  EXPECT_EQ(before->worker_pool().threads(), 2);
  EXPECT_EQ(before->worker_pool().queue_capacity(), 5);
  EXPECT_EQ(before->worker_pool().queue_depth(), 0);
  EXPECT_EQ(before->worker_pool().rejected(), 0);
  ASSERT_EQ(before->cache_tiers_size(), 2);
  EXPECT_EQ(before->cache_tiers(0).name(), "mesh_store");
  EXPECT_EQ(before->cache_tiers(1).name(), "hierarchy_cache");
  EXPECT_EQ(before->cache_tiers(0).capacity_bytes(), int64_t{256} << 20);
  EXPECT_EQ(before->cache_tiers(1).capacity_bytes(), int64_t{512} << 20);
  ExpectConsistent(before->plan_build_ms(), 0);

  absl::StatusOr<MeshSource> mesh =
      MeshSource::FromFile(graspd::testing::TestDataPath("meshes/spot.obj"));
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  ASSERT_TRUE(client.Upload(*mesh).ok());

  v1::PlanRequest plan;
  plan.set_mesh_id(mesh->id());
  plan.mutable_parameters()->set_reach_bound(0.3);
  double build_ms = 0.0;
  double solve_ms = 0.0;
  std::vector<v1::PlanResult> results;
  for (uint64_t seed : {1, 2, 3}) {
    plan.set_seed(seed);
    absl::StatusOr<client::PlanOutcome> outcome = client.PlanAsIs(plan);
    ASSERT_TRUE(outcome.ok()) << outcome.status();
    build_ms += 1e3 * outcome->result.build_seconds();
    solve_ms += 1e3 * outcome->result.solve_seconds();
    results.push_back(outcome->result);
  }
  const std::vector<int32_t> faces(results[0].best().faces().begin(),
                                   results[0].best().faces().end());
  v1::EvaluateGraspRequest evaluate;
  evaluate.mutable_faces()->set_mesh_id(mesh->id());
  for (int32_t f : faces) evaluate.mutable_faces()->add_faces(f);
  ASSERT_TRUE(client.Evaluate(evaluate).ok());

  // Failing calls: an unknown mesh (GetMesh, Plan) and a bad parameter (Plan).
  const std::string unknown(64, '0');
  EXPECT_EQ(client.GetMesh(unknown).status().code(), absl::StatusCode::kNotFound);
  v1::PlanRequest unknown_plan;
  unknown_plan.set_mesh_id(unknown);
  EXPECT_EQ(client.PlanAsIs(unknown_plan).status().code(), absl::StatusCode::kNotFound);
  v1::PlanRequest bad = plan;
  bad.set_restarts(0);
  EXPECT_EQ(client.PlanAsIs(bad).status().code(), absl::StatusCode::kInvalidArgument);

  // A call ends for the server (in_flight_calls) just after its client has the answer: poll
  // (bounded) until the last one has ended. Each poll counts once the next one is answered.
  absl::StatusOr<v1::GetServerStatsResponse> after;
  int polls = 0;
  do {
    if (polls > 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    after = client.GetServerStats();
    ASSERT_TRUE(after.ok()) << after.status();
    ++polls;
  } while (after->in_flight_calls() != 0 && polls < 250);
  const Counts expected = {{{"GetServerStats", "OK"}, polls},
                           {{"UploadMesh", "OK"}, 1},
                           {{"Plan", "OK"}, 3},
                           {{"Plan", "NOT_FOUND"}, 1},
                           {{"Plan", "INVALID_ARGUMENT"}, 1},
                           {{"EvaluateGrasp", "OK"}, 1},
                           {{"GetMesh", "NOT_FOUND"}, 1}};
  EXPECT_EQ(RequestCounts(*after), expected);
  EXPECT_EQ(after->in_flight_calls(), 0);
  EXPECT_GE(after->uptime_seconds(), before->uptime_seconds());
  EXPECT_GT(after->rss_bytes(), 0);
  EXPECT_EQ(after->mesh_bytes_received(), static_cast<int64_t>(mesh->bytes().size()));
  // One latency histogram per RPC that has finished, counting all its calls.
  std::map<std::string, int64_t> latency_counts;
  for (const v1::RpcLatency& latency : after->request_latency()) {
    latency_counts[latency.rpc()] = latency.latency_ms().count();
  }
  const std::map<std::string, int64_t> expected_latency_counts = {{"EvaluateGrasp", 1},
                                                                  {"GetMesh", 1},
                                                                  {"GetServerStats", polls},
                                                                  {"Plan", 5},
                                                                  {"UploadMesh", 1}};
  EXPECT_EQ(latency_counts, expected_latency_counts);

  // Histograms: one value per successful plan, summing to the PlanResults' times.
  ExpectConsistent(after->plan_queue_ms(), 3);
  ExpectConsistent(after->plan_build_ms(), 3);
  ExpectConsistent(after->plan_solve_ms(), 3);
  EXPECT_NEAR(after->plan_build_ms().sum_ms(), build_ms, 0.01);
  EXPECT_NEAR(after->plan_solve_ms().sum_ms(), solve_ms, 0.01);
  // The first plan built the hierarchy: its build time lands in its own bucket.
  const double first_build_ms = 1e3 * results[0].build_seconds();
  EXPECT_GE(after->plan_build_ms().bucket_counts(BucketOf(after->plan_build_ms(), first_build_ms)),
            1);

  // Caches: one mesh loaded, one hierarchy built then found twice.
  const v1::CacheTierStats* meshes = Tier(*after, "mesh_store");
  const v1::CacheTierStats* hierarchies = Tier(*after, "hierarchy_cache");
  ASSERT_NE(meshes, nullptr);
  ASSERT_NE(hierarchies, nullptr);
  EXPECT_EQ(meshes->builds(), 1);
  EXPECT_EQ(meshes->entries(), 1);
  EXPECT_GT(meshes->bytes_used(), 0);
  EXPECT_GE(meshes->hits(), 4);    // three plans and the evaluation found the mesh
  EXPECT_GE(meshes->misses(), 3);  // the upload's own load, GetMesh and Plan of `unknown`
  EXPECT_EQ(hierarchies->builds(), 1);
  EXPECT_EQ(hierarchies->misses(), 1);
  EXPECT_EQ(hierarchies->hits(), 2);
  EXPECT_EQ(hierarchies->joins(), 0);
  EXPECT_EQ(hierarchies->entries(), 1);
  EXPECT_GT(hierarchies->bytes_used(), 0);
  EXPECT_EQ(hierarchies->evictions(), 0);

  // A worker answers its call just before its task ends: wait for the pool to settle.
  absl::StatusOr<v1::GetServerStatsResponse> settled = after;
  for (int i = 0; i < 100 && settled.ok() && settled->worker_pool().active() != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    settled = client.GetServerStats();
  }
  ASSERT_TRUE(settled.ok()) << settled.status();
  EXPECT_EQ(settled->worker_pool().active(), 0);
  EXPECT_GE(settled->worker_pool().completed(), 5);  // upload, 3 plans, evaluation
  EXPECT_EQ(settled->worker_pool().rejected(), 0);

  // The periodic line (every second here).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!absl::StrContains(server.Log(), "graspd stats uptime_s=") &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_THAT(server.Log(), ::testing::HasSubstr("graspd stats uptime_s="));
  EXPECT_THAT(server.Log(), ::testing::HasSubstr("hierarchy_cache="));
  EXPECT_EQ(server.SignalAndWait(SIGTERM), 0);
}

TEST(ServerStatsTest, AFullQueueIsCountedAsResourceExhaustedAndRejected) {
  GraspdProcess server;
  ASSERT_TRUE(server.Start({"--workers", "1", "--queue", "0"}));
  GraspdClient client(server.address());
  absl::StatusOr<MeshSource> mesh =
      MeshSource::FromFile(graspd::testing::TestDataPath("meshes/stanford-bunny.obj"));
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  ASSERT_TRUE(client.Upload(*mesh).ok());
  // Plans that each take a while (many restarts on one worker), several at once: with no
  // queue, all but the one running are refused at once.
  v1::PlanRequest plan;
  plan.set_mesh_id(mesh->id());
  plan.set_restarts(8);
  constexpr int kCalls = 6;
  std::vector<absl::StatusCode> codes(kCalls);
  std::vector<std::thread> threads;
  for (int i = 0; i < kCalls; ++i) {
    threads.emplace_back([&, i] { codes[i] = client.PlanAsIs(plan).status().code(); });
  }
  for (std::thread& t : threads) t.join();
  int ok = 0;
  int exhausted = 0;
  for (absl::StatusCode code : codes) {
    ok += code == absl::StatusCode::kOk;
    exhausted += code == absl::StatusCode::kResourceExhausted;
  }
  ASSERT_EQ(ok + exhausted, kCalls);
  absl::StatusOr<v1::GetServerStatsResponse> stats = client.GetServerStats();
  ASSERT_TRUE(stats.ok()) << stats.status();
  const Counts counts = RequestCounts(*stats);
  const auto count = [&](const char* rpc, const char* code) {
    auto it = counts.find({rpc, code});
    return it == counts.end() ? int64_t{0} : it->second;
  };
  EXPECT_EQ(count("Plan", "OK"), ok);
  EXPECT_EQ(count("Plan", "RESOURCE_EXHAUSTED"), exhausted);
  EXPECT_EQ(stats->worker_pool().rejected(), exhausted);
  ExpectConsistent(stats->plan_solve_ms(), ok);
  EXPECT_EQ(stats->worker_pool().queue_capacity(), 0);
}

// ReadRssBytes and the histogram directly (no server).
TEST(ServerStatsTest, RssIsReadAndHistogramBoundsAreInclusive) {
  EXPECT_GT(ReadRssBytes(), 0);
  ServerStats stats;
  stats.RecordPlanTimes(0.001, 0.0, 0.0011);  // 1 ms (bucket 0), 0 ms, 1.1 ms (bucket 1)
  stats.RecordRequest("Plan", absl::StatusCode::kOk, 0.003);
  stats.RecordRequest("NoSuchRpc", absl::StatusCode::kInternal, 0.0);
  v1::GetServerStatsResponse out;
  stats.FillResponse(&out);
  EXPECT_EQ(out.plan_queue_ms().bucket_counts(0), 1);
  EXPECT_EQ(out.plan_build_ms().bucket_counts(0), 1);
  EXPECT_EQ(out.plan_solve_ms().bucket_counts(1), 1);
  EXPECT_NEAR(out.plan_solve_ms().sum_ms(), 1.1, 1e-9);
  EXPECT_EQ(stats.RequestCount("Plan", absl::StatusCode::kOk), 1);
  EXPECT_EQ(stats.RequestCount("other", absl::StatusCode::kInternal), 1);
  ASSERT_EQ(out.requests_size(), 2);
  EXPECT_EQ(out.requests(1).rpc(), "other");
  EXPECT_EQ(out.requests(1).code(), "INTERNAL");
  // Latency by RPC (3 ms: the bucket above 2 ms) and the bytes received (not negatives).
  ASSERT_EQ(out.request_latency_size(), 2);
  EXPECT_EQ(out.request_latency(0).rpc(), "Plan");
  EXPECT_EQ(out.request_latency(0).latency_ms().count(), 1);
  EXPECT_EQ(out.request_latency(0).latency_ms().bucket_counts(2), 1);
  EXPECT_NEAR(out.request_latency(0).latency_ms().sum_ms(), 3.0, 1e-9);
  EXPECT_EQ(out.request_latency(1).rpc(), "other");
  EXPECT_EQ(out.mesh_bytes_received(), 0);
  stats.RecordMeshBytesReceived(100);
  stats.RecordMeshBytesReceived(-5);
  stats.FillResponse(&out);
  EXPECT_EQ(out.mesh_bytes_received(), 100);
  AddCacheTier("x", {.capacity_bytes = 10, .bytes = 3, .hits = 2}, &out);
  EXPECT_THAT(FormatStatsLine(out), ::testing::HasSubstr("x=2/2_hits"));
}

}  // namespace
}  // namespace graspd::server
