// Integration test of graspd replicas sharing a real redis-server (graspd --redis), all on
// 127.0.0.1 with bounded waits:
// - three replicas behind one round_robin channel (with a retry policy on UNAVAILABLE): one
//   upload, 30 plans; every replica serves plans, the hierarchy is built once across them, and
//   a replica SIGKILLed between two calls costs no plan;
// - Redis slow, then killed mid-run: plans keep succeeding from local work, and graspd
//   recovers when Redis is back;
// - corrupt entries planted in Redis are detected, never served, rebuilt, and the plan equals
//   the normal one.
//
// Where a replica dies: between calls. A Plan is server-streamed; once the client has received
// a message of it, gRPC cannot retry it transparently (the retry policy only covers calls that
// got no response yet), so a replica killed mid-stream fails that one call with UNAVAILABLE
// and the caller would have to re-issue it. Killing between calls exercises what the issue
// asks for: the next call, picked onto the dead replica before the channel noticed, fails
// before any response and is retried on another one by the retry policy.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/common/content_hash.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/graspd_process.h"
#include "tests/server/redis_test_util.h"
#include "tests/server/stub_upload.h"
#include "tests/test_support.h"

namespace graspd::server {
namespace {

using Clock = std::chrono::steady_clock;
using graspd::testing::GraspdProcess;
using graspd::testing::RedisServerProcess;

constexpr std::chrono::seconds kCallTimeout{60};

constexpr char kServiceConfig[] = R"({
  "loadBalancingConfig": [{"round_robin": {}}],
  "methodConfig": [{
    "name": [{"service": "graspd.v1.GraspPlanner"}],
    "retryPolicy": {"maxAttempts": 4, "initialBackoff": "0.1s", "maxBackoff": "1s",
                    "backoffMultiplier": 2, "retryableStatusCodes": ["UNAVAILABLE"]}
  }]
})";

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string SpotBytes() {
  return graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/spot.obj"));
}

std::optional<std::string> LogField(absl::string_view line, absl::string_view key) {
  for (absl::string_view token : absl::StrSplit(line, ' ')) {
    if (absl::StartsWith(token, absl::StrCat(key, "="))) {
      return std::string(token.substr(key.size() + 1));
    }
  }
  return std::nullopt;
}

std::vector<std::string> RequestLines(const GraspdProcess& process, absl::string_view rpc) {
  std::vector<std::string> lines;
  for (absl::string_view line : absl::StrSplit(process.Log(), '\n')) {
    if (absl::StartsWith(line, absl::StrCat("graspd rpc=", rpc, " "))) lines.emplace_back(line);
  }
  return lines;
}

// Plan lines of `process` whose `key` is `value`.
int CountPlans(const GraspdProcess& process, absl::string_view key, absl::string_view value) {
  int n = 0;
  for (const std::string& line : RequestLines(process, "Plan")) n += LogField(line, key) == value;
  return n;
}

void SetDeadline(grpc::ClientContext* context) {
  context->set_deadline(std::chrono::system_clock::now() + kCallTimeout);
}

grpc::Status Upload(v1::GraspPlanner::Stub& stub, const std::string& bytes,
                    v1::UploadMeshResponse* response) {
  return graspd::server::testing::UploadThroughStub(stub, bytes, "spot.obj", response);
}

struct PlanOutcome {
  grpc::Status status;
  v1::PlanResult result;
  int messages = 0;
};

PlanOutcome Plan(v1::GraspPlanner::Stub& stub, const std::string& mesh_id, int top_faces = 100) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::PlanRequest request;
  request.set_mesh_id(mesh_id);
  request.set_seed(7);
  request.mutable_parameters()->set_reach_bound(0.5);
  request.mutable_parameters()->set_top_faces(top_faces);
  std::unique_ptr<grpc::ClientReader<v1::PlanResponse>> reader = stub.Plan(&context, request);
  PlanOutcome outcome;
  v1::PlanResponse response;
  while (reader->Read(&response)) {
    ++outcome.messages;
    if (response.has_result()) outcome.result = response.result();
  }
  outcome.status = reader->Finish();
  return outcome;
}

// The parts of a result that must not depend on where the hierarchy came from.
std::string Digest(const v1::PlanResult& result) {
  return absl::StrCat("faces ", absl::StrJoin(result.best().faces(), ","), " q ",
                      absl::StrFormat("%.17g", result.best().q()), " theta ",
                      absl::StrFormat("%.17g", result.best().theta()), " levels ",
                      absl::StrJoin(result.level_faces(), ","));
}

class RedisReplicasTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!graspd::testing::HaveRedisServer()) GTEST_SKIP() << "no redis-server installed";
    ASSERT_TRUE(redis_.Start());
  }

  // A replica on a free port with --redis, its stderr captured.
  ::testing::AssertionResult StartReplica(GraspdProcess& process) {
    return process.Start({"--workers", "2", "--redis", redis_.address(), "--redis_timeout_ms",
                          "200", "--grace_seconds", "1"},
                         /*capture_log=*/true);
  }

  static std::unique_ptr<v1::GraspPlanner::Stub> DirectStub(const GraspdProcess& process) {
    grpc::ChannelArguments args;
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    return v1::GraspPlanner::NewStub(
        grpc::CreateCustomChannel(process.address(), grpc::InsecureChannelCredentials(), args));
  }

  std::string HierarchyKey(const std::string& mesh_id, int top_faces = 100) const {
    return absl::StrCat("graspd:v1:hier:", mesh_id, ":4:", top_faces);
  }

  RedisServerProcess redis_;
};

TEST_F(RedisReplicasTest, RoundRobinOverThreeReplicasBuildsOnceAndSurvivesAKill) {
  GraspdProcess replicas[3];
  std::vector<std::string> addresses;
  for (GraspdProcess& replica : replicas) {
    ASSERT_TRUE(StartReplica(replica));
    addresses.push_back(replica.address());
  }
  grpc::ChannelArguments args;
  args.SetServiceConfigJSON(kServiceConfig);
  args.SetInt(GRPC_ARG_ENABLE_RETRIES, 1);
  const std::string target = absl::StrCat("ipv4:", absl::StrJoin(addresses, ","));
  std::shared_ptr<grpc::Channel> channel =
      grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args);
  std::unique_ptr<v1::GraspPlanner::Stub> stub = v1::GraspPlanner::NewStub(channel);

  const std::string bytes = SpotBytes();
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(*stub, bytes, &uploaded).ok());
  const std::string id = uploaded.mesh_id();
  ASSERT_EQ(id, Sha256Hex(bytes));

  constexpr int kPlans = 30;
  constexpr int kKillAfter = 15;
  std::vector<std::string> digests;
  std::vector<double> seconds;
  int failed = 0;
  for (int i = 0; i < kPlans; ++i) {
    if (i == kKillAfter) {
      // Every replica has served by now (round robin), the victim included.
      for (const GraspdProcess& replica : replicas) {
        EXPECT_GE(RequestLines(replica, "Plan").size(), 1u) << replica.Log();
      }
      replicas[1].Kill();  // SIGKILL, between two calls
    }
    const Clock::time_point start = Clock::now();
    PlanOutcome plan = Plan(*stub, id);
    seconds.push_back(SecondsSince(start));
    if (!plan.status.ok()) {
      ++failed;
      ADD_FAILURE() << "plan " << i << ": " << plan.status.error_code() << " "
                    << plan.status.error_message();
      continue;
    }
    digests.push_back(Digest(plan.result));
  }
  EXPECT_EQ(failed, 0);
  // Identical plans whatever tier served the hierarchy.
  ASSERT_FALSE(digests.empty());
  for (const std::string& digest : digests) EXPECT_EQ(digest, digests[0]);

  int plans = 0;
  int built = 0;
  int from_redis = 0;
  int mesh_from_redis = 0;
  int uploads = 0;
  for (const GraspdProcess& replica : replicas) {
    const std::vector<std::string> lines = RequestLines(replica, "Plan");
    EXPECT_GE(lines.size(), 1u);
    for (const std::string& line : lines) EXPECT_EQ(LogField(line, "status"), "OK") << line;
    plans += static_cast<int>(lines.size());
    built += CountPlans(replica, "hierarchy", "built");
    from_redis += CountPlans(replica, "hierarchy", "redis");
    mesh_from_redis += CountPlans(replica, "load", "redis");
    uploads += static_cast<int>(RequestLines(replica, "UploadMesh").size());
  }
  EXPECT_EQ(plans, kPlans);
  EXPECT_EQ(uploads, 1);
  EXPECT_EQ(built, 1);       // exactly one build across all replicas
  EXPECT_EQ(from_redis, 2);  // each other replica loaded it once, then had it cached
  EXPECT_EQ(mesh_from_redis, 2);
  // Timings, for the report.
  std::sort(seconds.begin(), seconds.end());
  std::cerr << "plan seconds: min " << seconds.front() << " median " << seconds[seconds.size() / 2]
            << " max " << seconds.back() << "\n";
  for (const GraspdProcess& replica : replicas) {
    for (const std::string& line : RequestLines(replica, "Plan")) {
      if (LogField(line, "hierarchy") != "cached") std::cerr << line << "\n";
    }
  }
}

TEST_F(RedisReplicasTest, SlowThenDeadRedisNeverFailsAPlan) {
  GraspdProcess a;
  GraspdProcess b;
  ASSERT_TRUE(StartReplica(a));
  ASSERT_TRUE(StartReplica(b));
  auto stub_a = DirectStub(a);
  auto stub_b = DirectStub(b);
  const std::string bytes = SpotBytes();
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(*stub_a, bytes, &uploaded).ok());
  const std::string id = uploaded.mesh_id();
  PlanOutcome first = Plan(*stub_a, id);
  ASSERT_TRUE(first.status.ok()) << first.status.error_message();
  const std::string expected = Digest(first.result);

  // Slow: Redis blocked for 2 s while B (which holds nothing) plans a new (u, o). The mesh GET
  // times out (200 ms): B does not know the mesh -> NOT_FOUND; a client uploads it again.
  std::thread sleeper([&] { redis_.Command({"DEBUG", "SLEEP", "2"}); });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  Clock::time_point start = Clock::now();
  PlanOutcome slow = Plan(*stub_b, id, 90);
  EXPECT_EQ(slow.status.error_code(), grpc::StatusCode::NOT_FOUND) << slow.status.error_message();
  EXPECT_LT(SecondsSince(start), 1.5);
  v1::UploadMeshResponse again;
  ASSERT_TRUE(Upload(*stub_b, bytes, &again).ok());
  start = Clock::now();
  slow = Plan(*stub_b, id, 90);  // backing off: no wait on Redis at all
  EXPECT_TRUE(slow.status.ok()) << slow.status.error_message();
  const double slow_seconds = SecondsSince(start);
  sleeper.join();
  EXPECT_EQ(CountPlans(b, "hierarchy", "built"), 1) << b.Log();
  EXPECT_TRUE(absl::StrContains(b.Log(), "using local caches only")) << b.Log();

  // Dead: kill Redis mid-run; every plan still succeeds, from the local caches or local work.
  redis_.Kill();
  for (int i = 0; i < 6; ++i) {
    v1::GraspPlanner::Stub& stub = i % 2 == 0 ? *stub_a : *stub_b;
    start = Clock::now();
    PlanOutcome plan = Plan(stub, id, i < 2 ? 100 : 80 + i);  // cached, then new builds
    EXPECT_TRUE(plan.status.ok()) << i << ": " << plan.status.error_message();
    EXPECT_LT(SecondsSince(start), 20.0);
    if (i < 2 && plan.status.ok()) {
      EXPECT_EQ(Digest(plan.result), expected);
    }
  }
  // A fresh replica cannot reach the mesh without Redis: NOT_FOUND, then upload and plan.
  GraspdProcess c;
  ASSERT_TRUE(StartReplica(c));
  auto stub_c = DirectStub(c);
  EXPECT_EQ(Plan(*stub_c, id).status.error_code(), grpc::StatusCode::NOT_FOUND);
  ASSERT_TRUE(Upload(*stub_c, bytes, &again).ok());
  PlanOutcome on_c = Plan(*stub_c, id);
  ASSERT_TRUE(on_c.status.ok()) << on_c.status.error_message();
  EXPECT_EQ(Digest(on_c.result), expected);

  // Redis back (empty, same port): after the backoff the replicas use it again.
  ASSERT_TRUE(redis_.Start());
  std::this_thread::sleep_for(std::chrono::seconds(9));  // > the longest backoff (8 s)
  PlanOutcome stored = Plan(*stub_c, id, 70);            // built on C, SET
  ASSERT_TRUE(stored.status.ok()) << stored.status.error_message();
  EXPECT_EQ(redis_.Command({"EXISTS", HierarchyKey(id, 70)}), "1");
  PlanOutcome shared = Plan(*stub_a, id, 70);
  ASSERT_TRUE(shared.status.ok()) << shared.status.error_message();
  EXPECT_EQ(CountPlans(a, "hierarchy", "redis"), 1) << a.Log();
  EXPECT_TRUE(absl::StrContains(a.Log(), "reachable again")) << a.Log();
  std::cerr << "plan on B while Redis was slow (backing off): " << slow_seconds << " s\n";
}

TEST_F(RedisReplicasTest, CorruptEntriesAreDetectedRebuiltAndGiveTheSamePlan) {
  GraspdProcess a;
  ASSERT_TRUE(StartReplica(a));
  auto stub_a = DirectStub(a);
  const std::string bytes = SpotBytes();
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(*stub_a, bytes, &uploaded).ok());
  const std::string id = uploaded.mesh_id();
  PlanOutcome normal = Plan(*stub_a, id);
  ASSERT_TRUE(normal.status.ok()) << normal.status.error_message();
  const std::string good = redis_.Command({"GET", HierarchyKey(id)}).value_or("");
  ASSERT_TRUE(MeshHierarchy::Deserialize(good).ok());

  // A corrupt hierarchy: detected, not served, rebuilt, overwritten.
  ASSERT_EQ(redis_.Command({"SET", HierarchyKey(id), "garbage"}), "OK");
  GraspdProcess b;
  ASSERT_TRUE(StartReplica(b));
  auto stub_b = DirectStub(b);
  PlanOutcome rebuilt = Plan(*stub_b, id);
  ASSERT_TRUE(rebuilt.status.ok()) << rebuilt.status.error_message();
  EXPECT_EQ(Digest(rebuilt.result), Digest(normal.result));
  EXPECT_EQ(CountPlans(b, "load", "redis"), 1) << b.Log();
  EXPECT_EQ(CountPlans(b, "hierarchy", "built"), 1) << b.Log();
  EXPECT_TRUE(absl::StrContains(b.Log(), "discarding corrupt entry " + HierarchyKey(id)))
      << b.Log();
  EXPECT_EQ(redis_.Command({"GET", HierarchyKey(id)}), good);

  // A corrupt mesh: not served (NOT_FOUND, so the client uploads again); the hierarchy B
  // stored is then used as is.
  ASSERT_EQ(redis_.Command({"SET", "graspd:v1:mesh:" + id, "graspd-mesh 1 obj\nnot a mesh"}), "OK");
  GraspdProcess c;
  ASSERT_TRUE(StartReplica(c));
  auto stub_c = DirectStub(c);
  EXPECT_EQ(Plan(*stub_c, id).status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(absl::StrContains(c.Log(), "discarding corrupt entry graspd:v1:mesh:" + id))
      << c.Log();
  v1::UploadMeshResponse again;
  ASSERT_TRUE(Upload(*stub_c, bytes, &again).ok());
  PlanOutcome on_c = Plan(*stub_c, id);
  ASSERT_TRUE(on_c.status.ok()) << on_c.status.error_message();
  EXPECT_EQ(Digest(on_c.result), Digest(normal.result));
  EXPECT_EQ(CountPlans(c, "hierarchy", "redis"), 1) << c.Log();
}

}  // namespace
}  // namespace graspd::server
