// Faults against the real graspd binary, each with a pass condition a user would check: a
// client process killed mid-stream (its worker is freed, memory does not grow), a hung client
// (reaped by keepalive within a ping period plus its timeout), SIGTERM during 20 concurrent
// streams (every stream ends within the grace period, OK or UNAVAILABLE, none hangs), a flood of
// uploads beyond the mesh cache budget (evictions, bounded memory, the plans in flight still
// succeed), and deadlines from 1 ms to minutes.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/graspd_process.h"
#include "tests/server/stub_upload.h"
#include "tests/server/wait_util.h"
#include "tests/test_support.h"

extern char** environ;

namespace graspd::server {
namespace {

using Clock = std::chrono::steady_clock;
using ::graspd::server::testing::UploadThroughStub;
using ::graspd::server::testing::WaitUntil;
using ::graspd::testing::GraspdProcess;

constexpr int64_t kMiB = int64_t{1} << 20;

std::string SpotPath() { return graspd::testing::TestDataPath("meshes/spot.obj"); }
std::string SpotBytes() { return graspd::testing::ReadFileOrDie(SpotPath()); }

std::chrono::system_clock::time_point In(std::chrono::milliseconds d) {
  return std::chrono::system_clock::now() + d;
}

// A graspd process and a stub on it.
struct Server {
  ::testing::AssertionResult Start(const std::vector<std::string>& args) {
    ::testing::AssertionResult started = process.Start(args, /*capture_log=*/true);
    if (started) {
      stub = v1::GraspPlanner::NewStub(
          grpc::CreateChannel(process.address(), grpc::InsecureChannelCredentials()));
    }
    return started;
  }

  v1::GetServerStatsResponse Stats() {
    grpc::ClientContext context;
    context.set_deadline(In(std::chrono::seconds(10)));
    v1::GetServerStatsResponse stats;
    const grpc::Status status = stub->GetServerStats(&context, {}, &stats);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return stats;
  }

  // Both the worker pool and the call counter are back to idle.
  bool Idle() {
    const v1::GetServerStatsResponse stats = Stats();
    return stats.worker_pool().active() == 0 && stats.worker_pool().queue_depth() == 0 &&
           stats.in_flight_calls() == 0;
  }

  std::string Upload(const std::string& bytes) {
    v1::UploadMeshResponse response;
    const grpc::Status status = UploadThroughStub(*stub, bytes, "mesh.obj", &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response.mesh_id();
  }

  // A Plan read to its end: its status and the number of messages.
  grpc::Status Plan(const v1::PlanRequest& request, std::chrono::milliseconds deadline,
                    int* messages = nullptr) {
    grpc::ClientContext context;
    context.set_deadline(In(deadline));
    std::unique_ptr<grpc::ClientReader<v1::PlanResponse>> reader = stub->Plan(&context, request);
    v1::PlanResponse message;
    int count = 0;
    while (reader->Read(&message)) ++count;
    if (messages) *messages = count;
    return reader->Finish();
  }

  GraspdProcess process;
  std::unique_ptr<v1::GraspPlanner::Stub> stub;
};

v1::PlanRequest PlanOn(const std::string& mesh_id, int restarts) {
  v1::PlanRequest request;
  request.set_mesh_id(mesh_id);
  request.set_restarts(restarts);
  request.mutable_parameters()->set_reach_bound(0.3);
  return request;
}

// Starts graspctl (a real client process) with `args`, its output discarded. The pid, or -1.
pid_t SpawnGraspctl(const std::vector<std::string>& args) {
  std::vector<std::string> argv_strings = {GRASPCTL_PATH};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return error == 0 ? pid : -1;
}

TEST(FaultTest, AClientKilledMidStreamFreesItsWorkerAndMemoryStaysFlat) {
  Server server;
  ASSERT_TRUE(server.Start({"--workers", "1", "--queue", "0"}));
  const std::string mesh_id = server.Upload(SpotBytes());
  // A worker counts as free before its answer is sent (issue 13): with one worker and no
  // queue, calls sent the moment the previous answer arrived are never refused.
  for (int i = 0; i < 10; ++i) {
    const grpc::Status warm_up = server.Plan(PlanOn(mesh_id, 1), std::chrono::seconds(60));
    ASSERT_TRUE(warm_up.ok()) << i << ": " << warm_up.error_code() << ": "
                              << warm_up.error_message();
  }
  const int64_t baseline_rss = server.Stats().rss_bytes();
  ASSERT_GT(baseline_rss, 0);

  constexpr int kKills = 5;
  for (int i = 0; i < kKills; ++i) {
    SCOPED_TRACE(absl::StrCat("kill ", i));
    // Minutes of work: only a kill ends it.
    const pid_t client =
        SpawnGraspctl({"plan", SpotPath(), "--server", server.process.address(), "--restarts",
                       "10000", "--r", "0.3", "--seed", std::to_string(i), "--timeout", "600"});
    ASSERT_GT(client, 0);
    const bool solving = WaitUntil([&] { return server.Stats().worker_pool().active() == 1; });
    kill(client, SIGKILL);
    int status = 0;
    ASSERT_EQ(waitpid(client, &status, 0), client);
    ASSERT_TRUE(solving) << "the killed client's plan never started";
    // The server notices the closed connection and stops the solver within a step.
    EXPECT_TRUE(WaitUntil([&] { return server.Idle(); }, std::chrono::seconds(10)))
        << "the worker was not freed after the client died";
  }
  // The only worker takes the next call at once (with --queue 0 a busy one would refuse it).
  EXPECT_TRUE(server.Plan(PlanOn(mesh_id, 1), std::chrono::seconds(60)).ok());
  const std::string log = server.process.Log();
  int cancelled = 0;
  for (size_t at = log.find("rpc=Plan"); at != std::string::npos;
       at = log.find("rpc=Plan", at + 1)) {
    cancelled += absl::StartsWith(log.substr(log.find("status=", at), 16), "status=CANCELLED");
  }
  EXPECT_EQ(cancelled, kKills) << log;
  // Each killed call held a stream, a solver and its restarts' results: none of it stays.
  const int64_t growth = server.Stats().rss_bytes() - baseline_rss;
  if (graspd::testing::kRssShowsLeaks) {
    EXPECT_LT(growth, 32 * kMiB) << "RSS grew by " << growth << " bytes after " << kKills
                                 << " killed clients";
  }
}

// A client that hangs (SIGSTOP: its kernel still ACKs TCP, but nothing answers HTTP/2 pings)
// holds its connection and its worker until keepalive reaps it: the server's ping goes
// unacknowledged for --keepalive_timeout_seconds and the transport is closed, which cancels the
// plan. A client that is merely slow to need its answer is not affected.
TEST(FaultTest, KeepaliveReapsAHungClientAndSparesHealthyLongCalls) {
  constexpr int kKeepaliveSeconds = 2;
  constexpr int kTimeoutSeconds = 2;
  Server server;
  ASSERT_TRUE(server.Start({"--workers", "1", "--queue", "0", "--keepalive_seconds",
                            std::to_string(kKeepaliveSeconds), "--keepalive_timeout_seconds",
                            std::to_string(kTimeoutSeconds)}));
  const std::string mesh_id = server.Upload(SpotBytes());

  // Healthy: a plan that spans several keepalive periods completes.
  const Clock::time_point healthy_start = Clock::now();
  EXPECT_TRUE(server.Plan(PlanOn(mesh_id, 60), std::chrono::minutes(5)).ok());
  const double healthy_s = std::chrono::duration<double>(Clock::now() - healthy_start).count();
  // (The healthy plan's worker counts as free once its answer is sent: the wait below sees the
  // client's plan, never the healthy one finishing.)

  const pid_t client =
      SpawnGraspctl({"plan", SpotPath(), "--server", server.process.address(), "--restarts",
                     "10000", "--r", "0.3", "--timeout", "600"});  // minutes of work
  ASSERT_GT(client, 0);
  const bool solving = WaitUntil([&] { return server.Stats().worker_pool().active() == 1; });
  kill(client, SIGSTOP);
  const Clock::time_point stopped = Clock::now();
  const bool reaped = solving && WaitUntil([&] { return server.Idle(); }, std::chrono::seconds(30));
  const double reaped_after_s = std::chrono::duration<double>(Clock::now() - stopped).count();
  kill(client, SIGKILL);
  int status = 0;
  ASSERT_EQ(waitpid(client, &status, 0), client);
  ASSERT_TRUE(solving) << "the client's plan never started";
  EXPECT_TRUE(reaped) << "the hung client still held its worker 30 s after it stopped";
  // It took an unanswered ping: at least the timeout (minus polling slack), at most a keepalive
  // period plus the timeout plus a solver step and scheduling.
  EXPECT_GE(reaped_after_s, kTimeoutSeconds - 0.5);
  EXPECT_LT(reaped_after_s, kKeepaliveSeconds + kTimeoutSeconds + 10.0);
  const std::string log = server.process.Log();
  const size_t last_plan = log.rfind("rpc=Plan");
  ASSERT_NE(last_plan, std::string::npos) << log;
  EXPECT_TRUE(absl::StartsWith(log.substr(log.find("status=", last_plan), 16), "status=CANCELLED"))
      << log;
  // The only worker takes the next call at once.
  EXPECT_TRUE(server.Plan(PlanOn(mesh_id, 1), std::chrono::seconds(60)).ok());
  std::printf("healthy plan %.1f s with %d s keepalive; hung client reaped after %.1f s\n",
              healthy_s, kKeepaliveSeconds, reaped_after_s);
}

// Issue 13: while a client that stopped reading (SIGSTOP) held a 10,000-restart plan, a
// 1-restart plan waited until keepalive reaped that client. Now the solver never waits for the
// network (updates are coalesced) and the stopped plan's workers are shared fairly, so other
// plans are answered while the stopped one is still in flight; keepalive then reaps it.
TEST(FaultTest, AStoppedClientOfATenThousandRestartPlanLeavesOtherPlansUnaffected) {
  Server server;
  ASSERT_TRUE(server.Start({"--workers", "2", "--queue", "4", "--keepalive_seconds", "20",
                            "--keepalive_timeout_seconds", "10"}));
  const std::string mesh_id = server.Upload(SpotBytes());
  ASSERT_TRUE(WaitUntil([&] { return server.Idle(); }, std::chrono::seconds(10)));
  const pid_t client =
      SpawnGraspctl({"plan", SpotPath(), "--server", server.process.address(), "--restarts",
                     "10000", "--r", "0.3", "--timeout", "600"});  // minutes of work
  ASSERT_GT(client, 0);
  const bool solving = WaitUntil([&] { return server.Stats().worker_pool().active() == 2; });
  kill(client, SIGSTOP);
  const Clock::time_point stopped = Clock::now();
  std::vector<grpc::Status> small;
  for (int i = 0; i < 3; ++i) {
    small.push_back(server.Plan(PlanOn(mesh_id, 1), std::chrono::seconds(60)));
  }
  const double small_done_after_s = std::chrono::duration<double>(Clock::now() - stopped).count();
  const bool reaped = WaitUntil([&] { return server.Idle(); }, std::chrono::seconds(90));
  const double reaped_after_s = std::chrono::duration<double>(Clock::now() - stopped).count();
  kill(client, SIGKILL);
  int status = 0;
  ASSERT_EQ(waitpid(client, &status, 0), client);
  ASSERT_TRUE(solving) << "the client's plan never took both workers";
  for (const grpc::Status& s : small) {
    EXPECT_TRUE(s.ok()) << s.error_code() << ": " << s.error_message();
  }
  // Every small plan's log line (written as it ends) comes before the stopped client's plan's.
  const std::string log = server.process.Log();
  const size_t big = log.find("restarts=10000");
  ASSERT_NE(big, std::string::npos) << log;
  int small_before_big = 0;
  for (size_t at = log.find("restarts=1 "); at != std::string::npos;
       at = log.find("restarts=1 ", at + 1)) {
    small_before_big += at < big;
  }
  EXPECT_EQ(small_before_big, 3)
      << "the small plans were answered only after the stopped client's plan had ended:\n"
      << log;
  EXPECT_TRUE(reaped) << "the stopped client's plan still held a worker 90 s after it stopped";
  std::printf("3 small plans done %.1f s after the client stopped; it was reaped after %.1f s\n",
              small_done_after_s, reaped_after_s);
}

TEST(FaultTest, SigtermDuringTwentyStreamsEndsEveryStreamWithinTheGracePeriod) {
  Server server;
  constexpr double kGraceSeconds = 3.0;
  ASSERT_TRUE(server.Start({"--workers", "2", "--queue", "32", "--grace_seconds", "3"}));
  const std::string mesh_id = server.Upload(SpotBytes());

  // 20 plans of ~2-3 s of work each (40+ s in all on 2 workers): a few finish within the
  // grace period, the rest are cut off by it.
  constexpr int kStreams = 20;
  struct Outcome {
    grpc::Status status;
    Clock::time_point end;
  };
  std::vector<Outcome> outcomes(kStreams);
  std::vector<std::thread> threads;
  for (int i = 0; i < kStreams; ++i) {
    threads.emplace_back([&, i] {
      outcomes[i].status = server.Plan(PlanOn(mesh_id, 30), std::chrono::minutes(5));
      outcomes[i].end = Clock::now();
    });
  }
  ASSERT_TRUE(WaitUntil([&] { return server.Stats().in_flight_calls() == kStreams; }))
      << "not all " << kStreams << " streams reached the server";
  const Clock::time_point signalled = Clock::now();
  server.process.Signal(SIGTERM);
  for (std::thread& t : threads) t.join();
  const int status = server.process.WaitForExit(std::chrono::seconds(10));
  ASSERT_NE(status, -1) << "graspd did not exit";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << server.process.Log();

  int ok = 0;
  int unavailable = 0;
  for (const Outcome& o : outcomes) {
    const double seconds = std::chrono::duration<double>(o.end - signalled).count();
    // The grace period, plus one hill-climbing step and the exit.
    EXPECT_LT(seconds, kGraceSeconds + 2.0) << o.status.error_message();
    if (o.status.ok()) {
      ++ok;
    } else {
      EXPECT_EQ(o.status.error_code(), grpc::StatusCode::UNAVAILABLE) << o.status.error_message();
      EXPECT_TRUE(absl::StrContains(o.status.error_message(), "retry")) << o.status.error_message();
      unavailable += o.status.error_code() == grpc::StatusCode::UNAVAILABLE;
    }
  }
  EXPECT_EQ(ok + unavailable, kStreams);
  EXPECT_GT(unavailable, 0) << "the work was meant to outlast the grace period";
}

const v1::CacheTierStats& MeshTier(const v1::GetServerStatsResponse& stats) {
  for (const v1::CacheTierStats& tier : stats.cache_tiers()) {
    if (tier.name() == "mesh_store") return tier;
  }
  ADD_FAILURE() << "no mesh_store tier";
  return v1::CacheTierStats::default_instance();
}

TEST(FaultTest, AFloodOfUploadsBeyondTheMeshBudgetEvictsAndThePlansInFlightSucceed) {
  // glibc gives each new thread that allocates an arena of its own (up to 8 per core): here
  // that showed as RSS steps of ~16 MB, one every few hundred uploads as gRPC's threads took
  // turns, bounded but larger than what this test looks for. One arena measures graspd's own
  // memory, not glibc's arena count.
  setenv("MALLOC_ARENA_MAX", "1", /*overwrite=*/1);
  Server server;
  constexpr int64_t kMeshBudget = kMiB / 2;  // 3 decoded spots
  ASSERT_TRUE(server.Start({"--workers", "3", "--mesh_bytes", std::to_string(kMeshBudget)}));
  const std::string spot = SpotBytes();
  server.Upload(spot);
  const int64_t per_mesh = MeshTier(server.Stats()).bytes_used();
  ASSERT_GT(per_mesh, 0);
  ASSERT_LE(2 * per_mesh, kMeshBudget) << "the budget must hold a few meshes";
  // Each flood uploads 4 budgets' worth of distinct meshes (a comment line makes new bytes, so
  // a new id and a new decode).
  const int flood_size = static_cast<int>(4 * kMeshBudget / per_mesh);
  int uploaded = 0;
  auto flood = [&] {
    for (int i = 0; i < flood_size; ++i, ++uploaded) {
      v1::UploadMeshResponse response;
      const grpc::Status status =
          UploadThroughStub(*server.stub, spot + "# flood " + std::to_string(uploaded) + "\n",
                            "flood.obj", &response);
      ASSERT_TRUE(status.ok()) << "upload " << uploaded << ": " << status.error_message();
    }
  };
  flood();  // warm-up: the allocator's arenas reach their working size

  // Two plans of one long task each (eta = 2: seconds) on a mesh that the next flood evicts
  // while they run; the third worker serves the uploads.
  const std::string mesh_id = server.Upload(spot + "# planned\n");
  v1::PlanRequest long_plan = PlanOn(mesh_id, 1);
  long_plan.mutable_parameters()->set_eta(2);
  long_plan.mutable_parameters()->set_adaptive(false);
  constexpr int kPlans = 2;
  std::atomic<int> plans_done{0};
  std::vector<grpc::Status> plan_status(kPlans);
  std::vector<std::thread> plans;
  for (int i = 0; i < kPlans; ++i) {
    plans.emplace_back([&, i] {
      plan_status[i] = server.Plan(long_plan, std::chrono::minutes(5));
      ++plans_done;
    });
  }
  ASSERT_TRUE(WaitUntil([&] { return server.Stats().worker_pool().active() == kPlans; }));
  flood();
  const bool plans_were_in_flight = plans_done.load() < kPlans;
  {
    grpc::ClientContext context;
    context.set_deadline(In(std::chrono::seconds(10)));
    v1::GetMeshRequest get;
    get.set_mesh_id(mesh_id);
    v1::GetMeshResponse got;
    EXPECT_EQ(server.stub->GetMesh(&context, get, &got).error_code(), grpc::StatusCode::NOT_FOUND)
        << "the flood did not evict the planned mesh";
  }
  for (std::thread& t : plans) t.join();
  for (const grpc::Status& s : plan_status) EXPECT_TRUE(s.ok()) << s.error_message();
  EXPECT_TRUE(plans_were_in_flight) << "the plans ended before the flood did: not a test";
  // Memory: after the plans (their hierarchy stays cached) and one more flood, 12 floods (48
  // budgets of meshes; all kept would be ~70 MB of raw and decoded meshes) leave RSS flat.
  flood();
  const int64_t baseline_rss = server.Stats().rss_bytes();
  constexpr int kFloods = 12;
  for (int i = 0; i < kFloods; ++i) flood();

  const v1::GetServerStatsResponse stats = server.Stats();
  const v1::CacheTierStats& meshes = MeshTier(stats);
  EXPECT_GE(meshes.evictions(), uploaded - kMeshBudget / per_mesh);
  EXPECT_LE(meshes.bytes_used(), kMeshBudget);
  const int64_t growth = stats.rss_bytes() - baseline_rss;
  if (graspd::testing::kRssShowsLeaks) {
    EXPECT_LT(growth, 8 * kMiB) << "RSS grew by " << growth << " bytes over "
                                << kFloods * flood_size << " uploads";
  }
}

TEST(FaultTest, DeadlinesFromOneMillisecondToMinutesAreHonoured) {
  Server server;
  ASSERT_TRUE(server.Start({"--workers", "2"}));
  const std::string mesh_id = server.Upload(SpotBytes());
  for (int ms : {1, 10, 100, 1000}) {
    SCOPED_TRACE(absl::StrCat("deadline ", ms, " ms"));
    const Clock::time_point start = Clock::now();
    const grpc::Status status =
        server.Plan(PlanOn(mesh_id, 10000), std::chrono::milliseconds(ms));  // minutes of work
    const double late_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - start).count() - ms;
    EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
    EXPECT_LT(late_ms, 1000.0);
    // The server stopped its solver too: the workers are idle again.
    EXPECT_TRUE(WaitUntil([&] { return server.Idle(); }, std::chrono::seconds(5)));
  }
  // Minutes: a plan that needs well under that completes.
  int messages = 0;
  const grpc::Status status = server.Plan(PlanOn(mesh_id, 2), std::chrono::minutes(5), &messages);
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_GT(messages, 1);
}

}  // namespace
}  // namespace graspd::server
