// Integration test of the graspd server: starts it on a free 127.0.0.1 port, in this process
// through the server library (server/graspd_server.h) unless a test is about the process
// (signals, start-up flags: those run the real graspd binary), and talks to it through the
// generated C++ stub. Every wait is bounded; a child is killed when a test ends without having
// stopped it.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <latch>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/common/content_hash.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/mesh/mesh_loader.h"
#include "core/search/executor.h"
#include "core/search/restarts.h"
#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "server/graspd_server.h"
#include "server/request_log.h"
#include "tests/core/mesh/mesh_test_util.h"
#include "tests/graspd_process.h"
#include "tests/in_process_graspd.h"
#include "tests/server/stub_upload.h"
#include "tests/server/wait_util.h"
#include "tests/test_support.h"

extern char** environ;

namespace graspd::server {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::chrono::seconds kExitTimeout{10};
constexpr std::chrono::seconds kCallTimeout{60};
constexpr int kSpotFaces = 5856;

std::string MeshBytes(const std::string& name) {
  return graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/" + name));
}
std::string SpotBytes() { return MeshBytes("spot.obj"); }
std::string BunnyBytes() { return MeshBytes("stanford-bunny.obj"); }

// The value of `key` in call metadata, or "" if absent.
std::string MetadataValue(const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
                          const std::string& key) {
  auto it = metadata.find(key);
  return it == metadata.end() ? "" : std::string(it->second.data(), it->second.size());
}

// The value of `key` in one key=value log line, or nullopt.
std::optional<std::string> LogField(const std::string& line, const std::string& key) {
  for (absl::string_view token : absl::StrSplit(line, ' ')) {
    if (absl::StartsWith(token, key + "=")) return std::string(token.substr(key.size() + 1));
  }
  return std::nullopt;
}

void SetDeadline(grpc::ClientContext* context) {
  context->set_deadline(std::chrono::system_clock::now() + kCallTimeout);
}

// The request log lines of `rpc` in `log` (lines of "graspd rpc=...").
std::vector<std::string> RequestLinesOf(const std::string& log, const std::string& rpc) {
  std::vector<std::string> lines;
  for (absl::string_view line : absl::StrSplit(log, '\n')) {
    if (absl::StartsWith(line, "graspd rpc=" + rpc + " ")) lines.emplace_back(line);
  }
  return lines;
}

// What the tests start graspd with in-process: a free port, 2 workers, else graspd's defaults.
GraspdServerOptions TestOptions() { return graspd::testing::InProcessGraspd::DefaultOptions(); }

// The graspd server of one test, in this process, and a stub on it.
class InProcessServer {
 public:
  // Starts the server. With `capture_log` its request log is kept for Log() instead of going
  // to the test's stderr.
  ::testing::AssertionResult Start(GraspdServerOptions options = TestOptions(),
                                   bool capture_log = false) {
    ::testing::AssertionResult started = server_.Start(std::move(options), capture_log);
    if (started) {
      channel_ = grpc::CreateChannel(target(), grpc::InsecureChannelCredentials());
      stub_ = v1::GraspPlanner::NewStub(channel_);
    }
    return started;
  }

  v1::GraspPlanner::Stub& stub() { return *stub_; }
  std::string target() const { return server_.address(); }

  // A stub on a channel of its own: its own connection (no subchannel shared with stub()'s),
  // with `args` added.
  std::unique_ptr<v1::GraspPlanner::Stub> NewStub(grpc::ChannelArguments args = {}) const {
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    return v1::GraspPlanner::NewStub(
        grpc::CreateCustomChannel(target(), grpc::InsecureChannelCredentials(), args));
  }

  // The request log so far (Start with capture_log), and its lines of `rpc`. Every line of a
  // request is written before the request's status is sent.
  std::string Log() const { return server_.Log(); }
  std::vector<std::string> RequestLines(const std::string& rpc) const {
    return RequestLinesOf(Log(), rpc);
  }

 private:
  graspd::testing::InProcessGraspd server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::GraspPlanner::Stub> stub_;
};

// The graspd process of one test (2 workers unless told otherwise) and a stub on it: for the
// tests of the process itself (signals, exit codes).
class ServerProcess {
 public:
  // Starts graspd and waits for its port. With `capture_log` its stderr goes to a file that
  // Log() reads, instead of the test's stderr.
  ::testing::AssertionResult Start(const std::vector<std::string>& extra_args = {},
                                   bool capture_log = false) {
    std::vector<std::string> args = {"--workers", "2"};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    ::testing::AssertionResult started = process_.Start(args, capture_log);
    if (started) {
      channel_ = grpc::CreateChannel(target(), grpc::InsecureChannelCredentials());
      stub_ = v1::GraspPlanner::NewStub(channel_);
    }
    return started;
  }

  int SignalAndWait(int signal) { return process_.SignalAndWait(signal); }
  void Signal(int signal) { process_.Signal(signal); }
  int WaitForExit(std::chrono::milliseconds timeout) { return process_.WaitForExit(timeout); }
  void Kill() { process_.Kill(); }

  v1::GraspPlanner::Stub& stub() { return *stub_; }
  std::string target() const { return process_.address(); }

  // A stub on a channel of its own: its own connection (no subchannel shared with stub()'s),
  // with `args` added.
  std::unique_ptr<v1::GraspPlanner::Stub> NewStub(grpc::ChannelArguments args = {}) const {
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    return v1::GraspPlanner::NewStub(
        grpc::CreateCustomChannel(target(), grpc::InsecureChannelCredentials(), args));
  }

  // What graspd wrote to stderr so far (Start with capture_log), and its request log lines of
  // `rpc`. Every line of a request is written before the request's status is sent.
  std::string Log() const { return process_.Log(); }
  std::vector<std::string> RequestLines(const std::string& rpc) const {
    return RequestLinesOf(Log(), rpc);
  }

 private:
  graspd::testing::GraspdProcess process_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::GraspPlanner::Stub> stub_;
};

grpc::Status Upload(v1::GraspPlanner::Stub& stub, const std::string& bytes,
                    const std::string& file_name, v1::UploadMeshResponse* response,
                    std::optional<int64_t> total_bytes = std::nullopt) {
  return graspd::server::testing::UploadThroughStub(stub, bytes, file_name, response, total_bytes);
}

struct PlanOutcome {
  grpc::Status status;
  std::vector<v1::PlanResponse> messages;
  // x-request-id of the server's initial and trailing metadata.
  std::string initial_request_id;
  std::string trailing_request_id;
};

// `request_id` (if set) is sent as x-request-id metadata.
PlanOutcome Plan(v1::GraspPlanner::Stub& stub, const v1::PlanRequest& request,
                 const std::string& request_id = "") {
  grpc::ClientContext context;
  SetDeadline(&context);
  if (!request_id.empty()) context.AddMetadata(kRequestIdKey, request_id);
  PlanOutcome outcome;
  std::unique_ptr<grpc::ClientReader<v1::PlanResponse>> reader = stub.Plan(&context, request);
  v1::PlanResponse message;
  while (reader->Read(&message)) outcome.messages.push_back(message);
  outcome.status = reader->Finish();
  outcome.initial_request_id = MetadataValue(context.GetServerInitialMetadata(), kRequestIdKey);
  outcome.trailing_request_id = MetadataValue(context.GetServerTrailingMetadata(), kRequestIdKey);
  return outcome;
}

// The PlanResult of a successful Plan (or a default one after a test failure).
v1::PlanResult ResultOf(const PlanOutcome& outcome) {
  EXPECT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  EXPECT_FALSE(outcome.messages.empty());
  if (outcome.messages.empty()) return {};
  EXPECT_TRUE(outcome.messages.back().has_result());
  return outcome.messages.back().result();
}

std::vector<int32_t> Faces(const v1::Grasp& grasp) {
  return {grasp.faces().begin(), grasp.faces().end()};
}

class GrpcServiceTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(server_.Start()); }
  InProcessServer server_;
};

// The same on a graspd process.
class GrpcServiceProcessTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(server_.Start()); }
  ServerProcess server_;
};

TEST_F(GrpcServiceTest, UploadReturnsTheSha256AndStatsAndIsCheapTheSecondTime) {
  const std::string bytes = SpotBytes();
  v1::UploadMeshResponse first;
  const grpc::Status status = Upload(server_.stub(), bytes, "spot.obj", &first);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(first.mesh_id(), Sha256Hex(bytes));
  EXPECT_EQ(first.stats().faces(), kSpotFaces);
  EXPECT_EQ(first.stats().bytes(), static_cast<int64_t>(bytes.size()));
  EXPECT_GT(first.stats().bounding_radius(), 0.0);
  EXPECT_FALSE(first.already_present());

  v1::UploadMeshResponse second;
  ASSERT_TRUE(Upload(server_.stub(), bytes, "spot.obj", &second).ok());
  EXPECT_EQ(second.mesh_id(), first.mesh_id());
  EXPECT_TRUE(second.already_present());
}

TEST_F(GrpcServiceTest, PlanStreamsOneUpdatePerLevelThenTheCoreLibrarysResult) {
  const std::string bytes = SpotBytes();
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(server_.stub(), bytes, "spot.obj", &uploaded).ok());

  v1::PlanRequest request;
  request.set_mesh_id(uploaded.mesh_id());
  request.set_seed(3);
  request.set_restarts(1);
  const PlanOutcome outcome = Plan(server_.stub(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();

  // The same solve in-process, on a hierarchy built from the same bytes.
  absl::StatusOr<LoadedMesh> loaded = LoadMeshFromBytes(bytes, {.format = MeshFormat::kObj});
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const SolverParameters params;
  absl::StatusOr<MeshHierarchy> hierarchy = MeshHierarchy::Build(
      loaded->mesh, {.coarsening_steps = params.coarsening_steps, .top_faces = params.top_faces});
  ASSERT_TRUE(hierarchy.ok()) << hierarchy.status();
  InlineExecutor executor;
  absl::StatusOr<RestartsResult> expected =
      RunRestarts(*hierarchy, params, {.seed = 3, .restarts = 1}, executor);
  ASSERT_TRUE(expected.ok()) << expected.status();
  const int num_levels = hierarchy->num_levels();
  ASSERT_GE(num_levels, 2);

  ASSERT_EQ(outcome.messages.size(), static_cast<size_t>(num_levels) + 1);
  for (int i = 0; i < num_levels; ++i) {
    ASSERT_TRUE(outcome.messages[i].has_level_update()) << "message " << i;
    const v1::LevelUpdate& update = outcome.messages[i].level_update();
    EXPECT_EQ(update.run(), 0);
    EXPECT_EQ(update.level(), num_levels - 1 - i);  // top level first, level 0 last
    EXPECT_EQ(update.num_levels(), num_levels);
    EXPECT_EQ(update.level_faces(), hierarchy->level(update.level()).mesh_N.num_faces());
    EXPECT_EQ(Faces(update.grasp()), expected->runs[0].levels[i].grasp.faces);
  }
  ASSERT_TRUE(outcome.messages.back().has_result());
  const v1::PlanResult& result = outcome.messages.back().result();
  EXPECT_EQ(result.mesh_id(), uploaded.mesh_id());
  const GraspReport& best = expected->best().final_grasp;
  EXPECT_EQ(result.best().level(), 0);
  EXPECT_EQ(Faces(result.best()), best.faces);
  EXPECT_EQ(result.best().q(), best.q);
  EXPECT_EQ(result.best().theta(), best.theta);
  EXPECT_EQ(result.best().reachability(), best.reachability);
  EXPECT_EQ(result.best().force_closed(), best.force_closed);
  ASSERT_EQ(result.runs_size(), 1);
  EXPECT_EQ(result.runs(0).seed(), expected->runs[0].seed);
  EXPECT_EQ(result.level_faces_size(), num_levels);
  EXPECT_FALSE(result.hierarchy_from_cache());

  // The second plan finds the hierarchy in the cache, and GetMesh lists it.
  const PlanOutcome again = Plan(server_.stub(), request);
  ASSERT_TRUE(again.status.ok()) << again.status.error_message();
  ASSERT_FALSE(again.messages.empty());
  EXPECT_TRUE(again.messages.back().result().hierarchy_from_cache());
  // Faster because nothing is built: the server's own build time, not a wall-clock race.
  EXPECT_LT(again.messages.back().result().build_seconds(), 0.1 * result.build_seconds());
  EXPECT_EQ(Faces(again.messages.back().result().best()), best.faces);

  grpc::ClientContext context;
  SetDeadline(&context);
  v1::GetMeshRequest get;
  get.set_mesh_id(uploaded.mesh_id());
  v1::GetMeshResponse info;
  ASSERT_TRUE(server_.stub().GetMesh(&context, get, &info).ok());
  EXPECT_EQ(info.stats().faces(), kSpotFaces);
  ASSERT_EQ(info.hierarchies_size(), 1);
  EXPECT_EQ(info.hierarchies(0).level_faces_size(), num_levels);
  EXPECT_EQ(info.hierarchies(0).level_faces(0), kSpotFaces);
}

TEST_F(GrpcServiceTest, PlanOnAnUnknownMeshIsNotFoundAndSaysToUpload) {
  v1::PlanRequest request;
  request.set_mesh_id(std::string(64, 'a'));
  const PlanOutcome outcome = Plan(server_.stub(), request);
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(outcome.status.error_message().find("UploadMesh"), std::string::npos);
  EXPECT_TRUE(outcome.messages.empty());
}

TEST_F(GrpcServiceTest, WhatCanBeCheckedWithoutTheMeshIsCheckedFirst) {
  // A bad parameter on an unknown mesh: fix the parameter, rather than upload for nothing.
  v1::PlanRequest request;
  request.set_mesh_id(std::string(64, 'a'));
  request.mutable_parameters()->set_contacts(0);
  PlanOutcome outcome = Plan(server_.stub(), request);
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(outcome.status.error_message().find("contacts"), std::string::npos);

  // Something that is no mesh id at all is a typo, not a mesh to upload.
  request.clear_parameters();
  request.set_mesh_id("spot.obj");
  outcome = Plan(server_.stub(), request);
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(outcome.status.error_message().find("64"), std::string::npos);
  request.set_mesh_id(std::string(64, 'A'));  // upper case is not what UploadMesh returns
  EXPECT_EQ(Plan(server_.stub(), request).status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  // Initial faces that the chosen initialisation would silently ignore.
  request.set_mesh_id(std::string(64, 'a'));
  request.set_init_method(v1::INIT_METHOD_RANDOM);
  request.add_initial_faces(1);
  request.add_initial_faces(2);
  request.add_initial_faces(3);
  outcome = Plan(server_.stub(), request);
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(outcome.status.error_message().find("INIT_METHOD_GIVEN"), std::string::npos);
}

TEST_F(GrpcServiceTest, PlanOnAnInlineMeshStoresItUnderItsSha256) {
  const std::string bytes = SpotBytes();
  v1::PlanRequest request;
  request.mutable_inline_mesh()->set_data(bytes);
  request.mutable_inline_mesh()->set_format(v1::MESH_FORMAT_OBJ);
  request.set_seed(3);
  const PlanOutcome outcome = Plan(server_.stub(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_FALSE(outcome.messages.empty());
  ASSERT_TRUE(outcome.messages.back().has_result());
  EXPECT_EQ(outcome.messages.back().result().mesh_id(), Sha256Hex(bytes));

  // Now known by id.
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::GetMeshRequest get;
  get.set_mesh_id(Sha256Hex(bytes));
  v1::GetMeshResponse info;
  const grpc::Status status = server_.stub().GetMesh(&context, get, &info);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(info.stats().faces(), kSpotFaces);
}

TEST_F(GrpcServiceTest, BadParametersAreInvalidArgument) {
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(server_.stub(), SpotBytes(), "spot.obj", &uploaded).ok());
  v1::PlanRequest request;
  request.set_mesh_id(uploaded.mesh_id());
  request.mutable_parameters()->set_contacts(1);
  PlanOutcome outcome = Plan(server_.stub(), request);
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(outcome.status.error_message().find("contacts"), std::string::npos);

  request.clear_parameters();
  request.mutable_parameters()->set_mu(-1.0);
  outcome = Plan(server_.stub(), request);
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  request.clear_parameters();
  request.set_restarts(0);
  outcome = Plan(server_.stub(), request);
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(outcome.status.error_message().find("restarts"), std::string::npos);
}

TEST_F(GrpcServiceTest, EvaluateGraspScoresFacesAndTheSamePointsAlike) {
  const std::string bytes = SpotBytes();
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(server_.stub(), bytes, "spot.obj", &uploaded).ok());
  v1::PlanRequest plan;
  plan.set_mesh_id(uploaded.mesh_id());
  plan.set_seed(3);
  const PlanOutcome planned = Plan(server_.stub(), plan);
  ASSERT_TRUE(planned.status.ok()) << planned.status.error_message();
  const v1::Grasp& best = planned.messages.back().result().best();

  v1::EvaluateGraspRequest request;
  request.mutable_faces()->set_mesh_id(uploaded.mesh_id());
  for (int32_t face : best.faces()) request.mutable_faces()->add_faces(face);
  v1::EvaluateGraspResponse by_faces;
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    const grpc::Status status = server_.stub().EvaluateGrasp(&context, request, &by_faces);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
  constexpr double kTolerance = 1e-9;
  EXPECT_NEAR(by_faces.grasp().q(), best.q(), kTolerance);
  EXPECT_NEAR(by_faces.grasp().theta(), best.theta(), kTolerance);
  EXPECT_NEAR(by_faces.grasp().reachability(), best.reachability(), kTolerance);
  EXPECT_EQ(by_faces.grasp().force_closed(), best.force_closed());
  ASSERT_EQ(by_faces.grasp().contacts_original_size(), best.faces_size());

  v1::EvaluateGraspRequest points;
  for (int i = 0; i < by_faces.grasp().contacts_normalized_size(); ++i) {
    *points.mutable_points()->add_positions() = by_faces.grasp().contacts_normalized(i);
    *points.mutable_points()->add_normals() = by_faces.grasp().normals(i);
  }
  v1::EvaluateGraspResponse by_points;
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    ASSERT_TRUE(server_.stub().EvaluateGrasp(&context, points, &by_points).ok());
  }
  EXPECT_NEAR(by_points.grasp().q(), by_faces.grasp().q(), kTolerance);
  EXPECT_NEAR(by_points.grasp().theta(), by_faces.grasp().theta(), kTolerance);

  // A repeated face and an unknown mesh are the caller's errors.
  request.mutable_faces()->set_faces(1, request.faces().faces(0));
  v1::EvaluateGraspResponse ignored;
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    EXPECT_EQ(server_.stub().EvaluateGrasp(&context, request, &ignored).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  request.mutable_faces()->set_mesh_id(std::string(64, 'b'));
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    EXPECT_EQ(server_.stub().EvaluateGrasp(&context, request, &ignored).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
}

TEST_F(GrpcServiceTest, GarbageUploadIsInvalidArgumentAndTheServerKeepsServing) {
  v1::UploadMeshResponse response;
  const grpc::Status garbage =
      Upload(server_.stub(), std::string(100000, '\x7f') + "not a mesh", "junk.obj", &response);
  EXPECT_EQ(garbage.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << garbage.error_message();

  // A chunk before the metadata.
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    auto writer = server_.stub().UploadMesh(&context, &response);
    v1::UploadMeshRequest chunk;
    chunk.set_chunk("v 0 0 0\n");
    writer->Write(chunk);
    writer->WritesDone();
    EXPECT_EQ(writer->Finish().error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }

  v1::UploadMeshResponse good;
  const grpc::Status status = Upload(server_.stub(), SpotBytes(), "spot.obj", &good);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(good.stats().faces(), kSpotFaces);
}

TEST_F(GrpcServiceTest, ADeadlineStopsTheSolverAndFreesTheWorkers) {
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(server_.stub(), SpotBytes(), "spot.obj", &uploaded).ok());
  v1::PlanRequest request;
  request.set_mesh_id(uploaded.mesh_id());
  request.set_restarts(10000);  // minutes of work
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(500));
    auto reader = server_.stub().Plan(&context, request);
    v1::PlanResponse message;
    while (reader->Read(&message)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  }
  // Both workers are free again: a small plan runs at once.
  request.set_restarts(1);
  const auto start = Clock::now();
  const PlanOutcome outcome = Plan(server_.stub(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(5));
}

TEST_F(GrpcServiceTest, ACancelledPlanStopsAndFreesTheWorkers) {
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(server_.stub(), SpotBytes(), "spot.obj", &uploaded).ok());
  v1::PlanRequest request;
  request.set_mesh_id(uploaded.mesh_id());
  request.set_restarts(10000);
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    auto reader = server_.stub().Plan(&context, request);
    v1::PlanResponse message;
    ASSERT_TRUE(reader->Read(&message));  // the solver is running
    context.TryCancel();
    while (reader->Read(&message)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  request.set_restarts(1);
  const auto start = Clock::now();
  const PlanOutcome outcome = Plan(server_.stub(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(5));
}

TEST(GrpcServiceLimitsTest, AnUploadOverTheByteLimitIsRefusedWithTheLimit) {
  InProcessServer server;
  GraspdServerOptions options = TestOptions();
  options.max_upload_bytes = 1000;
  ASSERT_TRUE(server.Start(options));
  v1::UploadMeshResponse response;
  const grpc::Status status = Upload(server.stub(), SpotBytes(), "spot.obj", &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(status.error_message().find("1000"), std::string::npos) << status.error_message();
}

// The server reserves room for the declared size (at most its limit) and hashes the chunks as
// they arrive: whatever the declaration, the stream's end compares it with what came, and the
// id is the SHA-256 of the bytes sent.
TEST(GrpcServiceLimitsTest, TheDeclaredSizeIsCheckedAgainstWhatArrivesUpToTheLimit) {
  InProcessServer server;
  GraspdServerOptions options = TestOptions();
  options.max_upload_bytes = size_t{64} << 20;
  ASSERT_TRUE(server.Start(options));
  const std::string spot = SpotBytes();
  const int64_t size = static_cast<int64_t>(spot.size());
  const int64_t limit = static_cast<int64_t>(options.max_upload_bytes);
  v1::UploadMeshResponse response;
  for (const int64_t declared : {size + 1, size - 1, int64_t{0}, limit}) {
    const grpc::Status status = Upload(server.stub(), spot, "spot.obj", &response, declared);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << declared;
    EXPECT_EQ(status.error_message(),
              absl::StrCat("the upload declared ", declared, " bytes but sent ", size));
  }
  const grpc::Status over = Upload(server.stub(), spot, "spot.obj", &response, limit + 1);
  EXPECT_EQ(over.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(absl::StrContains(over.error_message(), absl::StrCat("declares ", limit + 1)))
      << over.error_message();

  // A server allowing 1 TiB: the declaration alone reserves no more than 64 MiB.
  {
    InProcessServer huge;
    GraspdServerOptions huge_options = TestOptions();
    huge_options.max_upload_bytes = size_t{1} << 40;
    ASSERT_TRUE(huge.Start(huge_options));
    const int64_t declared = int64_t{1} << 40;
    const grpc::Status status = Upload(huge.stub(), spot, "spot.obj", &response, declared);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(status.error_message(),
              absl::StrCat("the upload declared ", declared, " bytes but sent ", size));
  }

  // Nothing was stored; the same bytes declared right, and gzip-compressed, upload under the
  // SHA-256 of what was sent.
  v1::UploadMeshResponse plain;
  ASSERT_TRUE(Upload(server.stub(), spot, "spot.obj", &plain).ok());
  EXPECT_EQ(plain.mesh_id(), Sha256Hex(spot));
  EXPECT_FALSE(plain.already_present());
  const std::string gzipped = graspd::testing::Gzip(spot);
  v1::UploadMeshResponse compressed;
  const grpc::Status status = Upload(server.stub(), gzipped, "spot.obj", &compressed);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(compressed.mesh_id(), Sha256Hex(gzipped));
  EXPECT_EQ(compressed.stats().faces(), kSpotFaces);
}

TEST(GrpcServiceLimitsTest, AFullQueueIsResourceExhaustedAtOnce) {
  InProcessServer server;
  GraspdServerOptions options = TestOptions();
  options.workers = 1;
  options.queue = 0;
  ASSERT_TRUE(server.Start(options));
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(server.stub(), SpotBytes(), "spot.obj", &uploaded).ok());
  v1::PlanRequest request;
  request.set_mesh_id(uploaded.mesh_id());
  request.set_restarts(10000);  // keeps the only worker busy
  // The upload's task may still hold the worker for a moment after its answer was sent: start
  // the busy plan once the worker is free.
  std::unique_ptr<grpc::ClientContext> busy_context;
  std::unique_ptr<grpc::ClientReader<v1::PlanResponse>> busy;
  v1::PlanResponse message;
  bool solving = false;
  for (int attempt = 0; attempt < 100 && !solving; ++attempt) {
    busy.reset();  // a reader must go before its context
    busy_context = std::make_unique<grpc::ClientContext>();
    SetDeadline(busy_context.get());
    busy = server.stub().Plan(busy_context.get(), request);
    solving = busy->Read(&message);
    if (!solving) {
      busy->Finish();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  ASSERT_TRUE(solving) << "the worker never became free";

  request.set_restarts(1);
  const auto start = Clock::now();
  const PlanOutcome refused = Plan(server.stub(), request);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused.status.error_message().find("retry"), std::string::npos)
      << refused.status.error_message();
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(2));  // refused at once, not queued

  busy_context->TryCancel();
  while (busy->Read(&message)) {
  }
  EXPECT_EQ(busy->Finish().error_code(), grpc::StatusCode::CANCELLED);
}

TEST_F(GrpcServiceProcessTest, SigtermStopsTheServerWithExitCodeZero) {
  {
    v1::GetMeshRequest request;
    request.set_mesh_id(std::string(64, 'd'));
    v1::GetMeshResponse response;
    grpc::ClientContext context;
    SetDeadline(&context);
    EXPECT_EQ(server_.stub().GetMesh(&context, request, &response).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  // The channel stays connected, as a real client's would. With nothing in flight the server
  // closes it at once instead of waiting for gRPC's graceful GOAWAY ping (about 5 s).
  const auto signalled = Clock::now();
  const int status = server_.SignalAndWait(SIGTERM);
  ASSERT_NE(status, -1) << "graspd did not exit within " << kExitTimeout.count() << " s";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_LT(Clock::now() - signalled, std::chrono::seconds(3));
}

// ---------------------------------------------------------------------------------------------
// Concurrency: single flight as the client sees it
// ---------------------------------------------------------------------------------------------

constexpr int kConcurrentCalls = 8;

// 8 workers, so that all the calls really run at the same time (their loads and builds overlap)
// instead of queueing behind two workers and finding the result cached.
TEST(GrpcServiceConcurrencyTest, ConcurrentIdenticalUploadsLoadTheMeshOnce) {
  InProcessServer server;
  GraspdServerOptions options = TestOptions();
  options.workers = kConcurrentCalls;
  ASSERT_TRUE(server.Start(options, true));
  const std::string bytes = BunnyBytes();
  std::vector<grpc::Status> statuses(kConcurrentCalls);
  std::vector<v1::UploadMeshResponse> responses(kConcurrentCalls);
  std::latch start(kConcurrentCalls);
  std::vector<std::thread> threads;
  for (int t = 0; t < kConcurrentCalls; ++t) {
    threads.emplace_back([&, t] {
      start.arrive_and_wait();
      statuses[t] = Upload(server.stub(), bytes, "bunny.obj", &responses[t]);
    });
  }
  for (std::thread& thread : threads) thread.join();
  int loaded = 0;
  for (int t = 0; t < kConcurrentCalls; ++t) {
    ASSERT_TRUE(statuses[t].ok()) << "upload " << t << ": " << statuses[t].error_message();
    EXPECT_EQ(responses[t].mesh_id(), Sha256Hex(bytes)) << "upload " << t;
    EXPECT_EQ(responses[t].stats().faces(), 69451) << "upload " << t;
    if (!responses[t].already_present()) ++loaded;
  }
  // Waiters for the one load report already_present too: it means "nothing was parsed again".
  EXPECT_EQ(loaded, 1);
  const std::vector<std::string> lines = server.RequestLines("UploadMesh");
  ASSERT_EQ(lines.size(), static_cast<size_t>(kConcurrentCalls)) << server.Log();
  int built = 0;
  int joined = 0;
  for (const std::string& line : lines) {
    built += LogField(line, "load") == "built";
    joined += LogField(line, "load") == "joined";
  }
  EXPECT_EQ(built, 1) << server.Log();
  // How much the uploads overlapped (not asserted: it depends on the scheduler).
  std::cout << "concurrent uploads: 1 loaded, " << joined << " waited for that load, "
            << kConcurrentCalls - 1 - joined << " found it stored" << std::endl;
}

TEST(GrpcServiceConcurrencyTest, ConcurrentIdenticalPlansBuildTheHierarchyOnce) {
  InProcessServer server;
  GraspdServerOptions options = TestOptions();
  options.workers = kConcurrentCalls;
  ASSERT_TRUE(server.Start(options, true));
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(server.stub(), BunnyBytes(), "bunny.obj", &uploaded).ok());

  // Half the requests spell the defaults out: the same effective request, the same digest.
  v1::PlanRequest implicit;
  implicit.set_mesh_id(uploaded.mesh_id());
  implicit.set_seed(5);
  v1::PlanRequest explicit_defaults = implicit;
  explicit_defaults.set_restarts(1);
  explicit_defaults.set_init_method(v1::INIT_METHOD_RANDOM);
  explicit_defaults.mutable_parameters()->set_contacts(3);
  explicit_defaults.mutable_parameters()->set_mu(1.0);
  explicit_defaults.mutable_parameters()->set_coarsening_steps(4);
  explicit_defaults.mutable_parameters()->set_top_faces(100);

  std::vector<PlanOutcome> outcomes(kConcurrentCalls);
  std::latch start(kConcurrentCalls);
  std::vector<std::thread> threads;
  for (int t = 0; t < kConcurrentCalls; ++t) {
    threads.emplace_back([&, t] {
      start.arrive_and_wait();
      outcomes[t] = Plan(server.stub(), t % 2 == 0 ? implicit : explicit_defaults);
    });
  }
  for (std::thread& thread : threads) thread.join();
  int built = 0;
  std::vector<v1::PlanResult> results;
  for (int t = 0; t < kConcurrentCalls; ++t) {
    ASSERT_TRUE(outcomes[t].status.ok())
        << "plan " << t << ": " << outcomes[t].status.error_message();
    results.push_back(ResultOf(outcomes[t]));
    if (!results.back().hierarchy_from_cache()) ++built;
  }
  EXPECT_EQ(built, 1) << "exactly one Plan may report building the hierarchy";
  for (int t = 1; t < kConcurrentCalls; ++t) {
    EXPECT_EQ(Faces(results[t].best()), Faces(results[0].best())) << "plan " << t;
    EXPECT_EQ(results[t].best().q(), results[0].best().q()) << "plan " << t;
    EXPECT_EQ(results[t].best().theta(), results[0].best().theta()) << "plan " << t;
  }

  const std::vector<std::string> lines = server.RequestLines("Plan");
  ASSERT_EQ(lines.size(), static_cast<size_t>(kConcurrentCalls)) << server.Log();
  std::set<std::string> digests;
  int built_lines = 0;
  for (const std::string& line : lines) {
    digests.insert(LogField(line, "params").value_or("missing"));
    built_lines += LogField(line, "hierarchy") == "built";
    EXPECT_EQ(LogField(line, "status"), "OK") << line;
  }
  EXPECT_EQ(digests.size(), 1u) << server.Log();
  EXPECT_EQ(digests.begin()->size(), kParamsDigestLength) << *digests.begin();
  EXPECT_EQ(built_lines, 1) << server.Log();

  // Another seed is another request.
  v1::PlanRequest other = implicit;
  other.set_seed(6);
  ASSERT_TRUE(Plan(server.stub(), other).status.ok());
  const std::vector<std::string> after = server.RequestLines("Plan");
  ASSERT_EQ(after.size(), static_cast<size_t>(kConcurrentCalls) + 1);
  EXPECT_NE(LogField(after.back(), "params"), *digests.begin()) << after.back();

  grpc::ClientContext context;
  SetDeadline(&context);
  v1::GetMeshRequest get;
  get.set_mesh_id(uploaded.mesh_id());
  v1::GetMeshResponse info;
  ASSERT_TRUE(server.stub().GetMesh(&context, get, &info).ok());
  EXPECT_EQ(info.hierarchies_size(), 1);
}

// ---------------------------------------------------------------------------------------------
// Backpressure
// ---------------------------------------------------------------------------------------------

// A client that stops reading never makes the solver wait (issue 13: it did, holding its
// workers): past the server's 64 queued messages an update replaces the queued one of its run,
// so the server holds at most about one message per run, the newest. The client's HTTP/2
// window is kept small (no BDP growth): with gRPC's defaults the transport alone takes this
// whole stream (~120 KB) while the client sleeps, and the server's queue would never fill.
TEST(GrpcServiceBackpressureTest, ASlowReaderGetsTheNewestUpdateOfEveryRunAndTheSolverNeverWaits) {
  InProcessServer server;
  ASSERT_TRUE(server.Start());
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(server.stub(), SpotBytes(), "spot.obj", &uploaded).ok());
  constexpr int kRestarts = 64;
  v1::PlanRequest request;
  request.set_mesh_id(uploaded.mesh_id());
  request.set_restarts(kRestarts);
  request.set_seed(11);

  // The same request read at full speed: the expected result and how long a run takes.
  const PlanOutcome fast = Plan(server.stub(), request);
  const v1::PlanResult expected = ResultOf(fast);
  ASSERT_EQ(expected.runs_size(), kRestarts);
  const int num_levels = expected.level_faces_size();
  ASSERT_GE(num_levels, 2);
  // Long enough that a solver left alone finishes during the stall, however busy the machine
  // is (3x the unhindered solve, at least 2 s); one that waited for the reader cannot.
  const double stall_seconds = std::max(2.0, 3.0 * expected.solve_seconds());
  const auto stall = std::chrono::duration<double>(stall_seconds);

  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  args.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 16 << 10);
  std::unique_ptr<v1::GraspPlanner::Stub> stub = server.NewStub(args);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::duration_cast<std::chrono::milliseconds>(stall) + kCallTimeout);
  std::unique_ptr<grpc::ClientReader<v1::PlanResponse>> reader = stub->Plan(&context, request);
  std::vector<v1::PlanResponse> messages;
  v1::PlanResponse message;
  ASSERT_TRUE(reader->Read(&message));  // the solver is running
  messages.push_back(message);
  std::this_thread::sleep_for(stall);
  while (reader->Read(&message)) {
    messages.push_back(message);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // and stays a slow reader
  }
  const grpc::Status status = reader->Finish();
  ASSERT_TRUE(status.ok()) << status.error_message();

  // Each run's updates in order (levels top first, never repeated), then the result; every
  // run's last level arrives (the newest update of a run is never dropped).
  ASSERT_LE(messages.size(), static_cast<size_t>(kRestarts * num_levels) + 1);
  std::vector<int> last_level(kRestarts, num_levels);
  std::vector<double> last_elapsed(kRestarts, 0.0);
  for (size_t i = 0; i + 1 < messages.size(); ++i) {
    ASSERT_TRUE(messages[i].has_level_update()) << "message " << i;
    const v1::LevelUpdate& update = messages[i].level_update();
    ASSERT_GE(update.run(), 0);
    ASSERT_LT(update.run(), kRestarts);
    EXPECT_LT(update.level(), last_level[update.run()]) << "message " << i;
    last_level[update.run()] = update.level();
    EXPECT_GE(update.elapsed_seconds(), last_elapsed[update.run()]) << "message " << i;
    last_elapsed[update.run()] = update.elapsed_seconds();
  }
  for (int run = 0; run < kRestarts; ++run) EXPECT_EQ(last_level[run], 0) << "run " << run;
  ASSERT_TRUE(messages.back().has_result());
  const v1::PlanResult& result = messages.back().result();
  EXPECT_EQ(Faces(result.best()), Faces(expected.best()));
  EXPECT_EQ(result.best().theta(), expected.best().theta());
  ASSERT_EQ(result.runs_size(), kRestarts);
  for (int run = 0; run < kRestarts; ++run) {
    EXPECT_EQ(Faces(result.runs(run).final_grasp()), Faces(expected.runs(run).final_grasp()))
        << "run " << run;
  }

  // The solver did not wait for the reader: it finished within the stall.
  std::cout << "slow reader: " << stall_seconds << " s stall; solve " << result.solve_seconds()
            << " s (unhindered " << expected.solve_seconds() << " s); " << messages.size() - 1
            << " of " << kRestarts * num_levels << " updates delivered" << std::endl;
  EXPECT_LT(result.solve_seconds(), stall_seconds);
}

// ---------------------------------------------------------------------------------------------
// Draining
// ---------------------------------------------------------------------------------------------

TEST(GrpcServiceDrainTest, WhileDrainingNewCallsAreUnavailableAndTheInFlightPlanCompletes) {
  // An upper bound: graspd exits as soon as the plan is done (1-2 s in the release build, ~10 s
  // under ASan).
  constexpr int kGraceSeconds = 60;
  ServerProcess server;
  ASSERT_TRUE(server.Start({"--grace_seconds", std::to_string(kGraceSeconds)}, true));
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(server.stub(), SpotBytes(), "spot.obj", &uploaded).ok());
  constexpr int kRestarts = 32;  // ~1-2 s of solving
  v1::PlanRequest request;
  request.set_mesh_id(uploaded.mesh_id());
  request.set_restarts(kRestarts);

  std::atomic<bool> plan_running{false};
  std::atomic<bool> plan_done{false};
  PlanOutcome long_plan;
  std::thread plan_thread([&] {
    std::unique_ptr<v1::GraspPlanner::Stub> stub = server.NewStub();
    grpc::ClientContext context;
    SetDeadline(&context);
    std::unique_ptr<grpc::ClientReader<v1::PlanResponse>> reader = stub->Plan(&context, request);
    v1::PlanResponse message;
    while (reader->Read(&message)) {
      long_plan.messages.push_back(message);
      plan_running = true;
    }
    long_plan.status = reader->Finish();
    plan_done = true;
  });
  const bool started = graspd::server::testing::WaitUntil([&] { return plan_running.load(); });
  if (!started) {
    plan_thread.join();
    FAIL() << "the long plan sent nothing";
  }
  const auto signalled = Clock::now();
  server.Signal(SIGTERM);

  // A new call on a new connection: refused once the server is draining, while the long plan
  // still runs, with a message saying to retry.
  grpc::Status refused;
  bool refused_while_plan_ran = false;
  while (Clock::now() < signalled + std::chrono::seconds(5)) {
    std::unique_ptr<v1::GraspPlanner::Stub> stub = server.NewStub();
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(500));
    v1::GetMeshRequest get;
    get.set_mesh_id(uploaded.mesh_id());
    v1::GetMeshResponse info;
    refused = stub->GetMesh(&context, get, &info);
    if (refused.error_code() == grpc::StatusCode::UNAVAILABLE) {
      refused_while_plan_ran = !plan_done;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::UNAVAILABLE) << refused.error_message();
  EXPECT_NE(refused.error_message().find("draining"), std::string::npos) << refused.error_message();
  EXPECT_TRUE(refused_while_plan_ran) << "the plan ended before the server refused a call";

  plan_thread.join();
  EXPECT_TRUE(long_plan.status.ok()) << long_plan.status.error_message();
  ASSERT_FALSE(long_plan.messages.empty());
  ASSERT_TRUE(long_plan.messages.back().has_result());
  EXPECT_EQ(long_plan.messages.back().result().runs_size(), kRestarts);

  const int status = server.WaitForExit(std::chrono::seconds(kGraceSeconds + 2));
  const double exit_seconds = std::chrono::duration<double>(Clock::now() - signalled).count();
  ASSERT_NE(status, -1) << "graspd did not exit within the grace period\n" << server.Log();
  ASSERT_TRUE(WIFEXITED(status)) << server.Log();
  EXPECT_EQ(WEXITSTATUS(status), 0) << server.Log();
  EXPECT_LE(exit_seconds, kGraceSeconds + 1.0) << server.Log();
  std::cout << "drain: exited " << exit_seconds << " s after SIGTERM" << std::endl;
}

// ---------------------------------------------------------------------------------------------
// Bad uploads
// ---------------------------------------------------------------------------------------------

struct BadUpload {
  std::string name;  // for messages
  std::string bytes;
  std::string file_name;
  std::string expected_message;  // a substring of the error
};

::testing::AssertionResult RejectedWith(v1::GraspPlanner::Stub& stub, const BadUpload& upload,
                                        grpc::StatusCode code) {
  v1::UploadMeshResponse response;
  const grpc::Status status = Upload(stub, upload.bytes, upload.file_name, &response);
  if (status.error_code() != code ||
      !absl::StrContains(status.error_message(), upload.expected_message)) {
    return ::testing::AssertionFailure()
           << upload.name << ": code " << status.error_code() << " message \""
           << status.error_message() << "\"; expected code " << code << " and \""
           << upload.expected_message << "\"";
  }
  return ::testing::AssertionSuccess();
}

// Half of `bytes`: cut in the middle of the data, as a broken transfer would.
std::string Cut(const std::string& bytes) { return bytes.substr(0, bytes.size() / 2); }

TEST_F(GrpcServiceTest, BadUploadsAreInvalidArgumentSayingWhyAndTheServerKeepsServing) {
  const std::string spot = SpotBytes();
  absl::StatusOr<LoadedMesh> loaded = LoadMeshFromBytes(spot, {.format = MeshFormat::kObj});
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const std::string cube = MeshBytes("cube.obj");
  const std::vector<BadUpload> uploads = {
      // spot.obj's vertex records fill its first half: a cut there leaves no faces. (A cut among
      // the `f` lines leaves a smaller valid OBJ, which nothing in the format can tell apart.)
      {"OBJ cut in the vertices", spot.substr(0, spot.size() / 3), "spot.obj", "no triangles"},
      {"binary PLY cut", Cut(graspd::testing::WriteBinaryPly(loaded->mesh)), "spot.ply",
       "element counts"},
      {"binary STL cut", Cut(graspd::testing::ExportWithAssimp(spot, "stlb")), "spot.stl", "STL"},
      {"ASCII STL cut", Cut(graspd::testing::ExportWithAssimp(spot, "stl")), "spot.stl",
       "incomplete"},
      {"OBJ with a NaN vertex", cube + "v nan 0 0\n", "nan.obj", "non-finite"},
      {"OBJ with an overflowing vertex", cube + "v 1e400 0 0\n", "inf.obj", "non-finite"},
  };
  for (const BadUpload& upload : uploads) {
    EXPECT_TRUE(RejectedWith(server_.stub(), upload, grpc::StatusCode::INVALID_ARGUMENT));
  }

  // Chunks that add up to less than the declared size.
  {
    v1::UploadMeshResponse response;
    const grpc::Status short_upload =
        Upload(server_.stub(), spot, "spot.obj", &response, static_cast<int64_t>(spot.size()) + 1);
    EXPECT_EQ(short_upload.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_TRUE(absl::StrContains(short_upload.error_message(), "declared"))
        << short_upload.error_message();
  }

  // The server still loads and plans.
  v1::UploadMeshResponse good;
  const grpc::Status status = Upload(server_.stub(), spot, "spot.obj", &good);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(good.stats().faces(), kSpotFaces);
  v1::PlanRequest request;
  request.set_mesh_id(good.mesh_id());
  const v1::PlanResult result = ResultOf(Plan(server_.stub(), request));
  EXPECT_EQ(result.best().faces_size(), 3);
}

// assimp alone would read a truncated ASCII PLY as the whole mesh (zeros for what is missing);
// the loader checks every record.
TEST_F(GrpcServiceTest, ATruncatedAsciiPlyIsInvalidArgument) {
  absl::StatusOr<LoadedMesh> loaded = LoadMeshFromBytes(SpotBytes(), {.format = MeshFormat::kObj});
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_TRUE(RejectedWith(
      server_.stub(),
      {"ASCII PLY cut", Cut(graspd::testing::WriteAsciiPly(loaded->mesh)), "spot.ply", "PLY"},
      grpc::StatusCode::INVALID_ARGUMENT));
}

TEST(GrpcServiceLimitsTest, AMeshOverTheFaceLimitIsRefusedWithTheLimitAndSmallerOnesPlan) {
  InProcessServer server;
  GraspdServerOptions options = TestOptions();
  options.max_faces = 1000;
  ASSERT_TRUE(server.Start(options));
  v1::UploadMeshResponse response;
  const grpc::Status refused = Upload(server.stub(), SpotBytes(), "spot.obj", &response);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(absl::StrContains(refused.error_message(), "5856")) << refused.error_message();
  EXPECT_TRUE(absl::StrContains(refused.error_message(), "1000")) << refused.error_message();
  EXPECT_TRUE(absl::StrContains(refused.error_message(), "simplify")) << refused.error_message();

  // Inline meshes are held to the same limit.
  v1::PlanRequest inline_request;
  inline_request.mutable_inline_mesh()->set_data(SpotBytes());
  inline_request.mutable_inline_mesh()->set_file_name("spot.obj");
  EXPECT_EQ(Plan(server.stub(), inline_request).status.error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);

  v1::UploadMeshResponse cube;
  const grpc::Status status = Upload(server.stub(), MeshBytes("cube.obj"), "cube.obj", &cube);
  ASSERT_TRUE(status.ok()) << status.error_message();
  v1::PlanRequest request;
  request.set_mesh_id(cube.mesh_id());
  EXPECT_TRUE(ResultOf(Plan(server.stub(), request)).best().force_closed());
}

// ---------------------------------------------------------------------------------------------
// Start-up flags
// ---------------------------------------------------------------------------------------------

TEST(GrpcServiceFlagsTest, OutOfRangeFlagsAreReportedAndExitTwoBeforeServing) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--workers", "0"}, "--workers"},
      {{"--workers", "-3"}, "--workers"},
      {{"--queue", "-1"}, "--queue"},
      {{"--cache_bytes", "-1"}, "--cache_bytes"},
      {{"--mesh_bytes", "0"}, "--mesh_bytes"},
      {{"--max_upload_bytes", "-5"}, "--max_upload_bytes"},
      {{"--max_inline_bytes", "-1"}, "--max_inline_bytes"},
      {{"--max_inline_bytes", "4294967296"}, "--max_inline_bytes"},
      {{"--max_faces", "0"}, "--max_faces"},
      {{"--grace_seconds", "-1"}, "--grace_seconds"},
      {{"--grace_seconds", "nan"}, "--grace_seconds"},
      {{"stray"}, "stray"},
  };
  for (const auto& [args, named] : cases) {
    EXPECT_TRUE(graspd::testing::RefusedAtStartup(args, named));
  }
}

// ---------------------------------------------------------------------------------------------
// Request ids
// ---------------------------------------------------------------------------------------------

TEST(GrpcServiceRequestIdTest, TheClientsRequestIdIsEchoedAndLoggedAndAMissingOneIsMade) {
  InProcessServer server;
  ASSERT_TRUE(server.Start(TestOptions(), true));
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(server.stub(), SpotBytes(), "spot.obj", &uploaded).ok());
  v1::PlanRequest request;
  request.set_mesh_id(uploaded.mesh_id());

  // A streaming call that succeeds: in the initial metadata (only, so that a trailers-only
  // error response does not carry the header twice), and in the log.
  const PlanOutcome planned = Plan(server.stub(), request, "client-req-42");
  ASSERT_TRUE(planned.status.ok()) << planned.status.error_message();
  EXPECT_EQ(planned.initial_request_id, "client-req-42");
  EXPECT_EQ(planned.trailing_request_id, "");

  // A unary call that fails.
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    context.AddMetadata(kRequestIdKey, "client-req-43");
    v1::GetMeshRequest get;
    get.set_mesh_id(std::string(64, 'e'));
    v1::GetMeshResponse info;
    EXPECT_EQ(server.stub().GetMesh(&context, get, &info).error_code(),
              grpc::StatusCode::NOT_FOUND);
    // A trailers-only response: the client library files the header under one of the two.
    const std::string echoed = MetadataValue(context.GetServerInitialMetadata(), kRequestIdKey) +
                               MetadataValue(context.GetServerTrailingMetadata(), kRequestIdKey);
    EXPECT_EQ(echoed, "client-req-43");
  }

  // No id, or one that cannot go into a log line as it is: the server makes a fresh one.
  const PlanOutcome no_id = Plan(server.stub(), request);
  const PlanOutcome spaced = Plan(server.stub(), request, "two words");
  const PlanOutcome too_long = Plan(server.stub(), request, std::string(65, 'x'));
  std::set<std::string> made;
  for (const PlanOutcome* outcome : {&no_id, &spaced, &too_long}) {
    ASSERT_TRUE(outcome->status.ok()) << outcome->status.error_message();
    EXPECT_TRUE(IsSaneRequestId(outcome->initial_request_id)) << outcome->initial_request_id;
    made.insert(outcome->initial_request_id);
  }
  EXPECT_EQ(made.size(), 3u) << "every call gets its own id";
  EXPECT_EQ(made.count("two words"), 0u);

  const std::vector<std::string> plans = server.RequestLines("Plan");
  ASSERT_EQ(plans.size(), 4u) << server.Log();
  EXPECT_EQ(LogField(plans[0], "request_id"), "client-req-42") << plans[0];
  EXPECT_EQ(LogField(plans[0], "mesh"), uploaded.mesh_id()) << plans[0];
  for (const char* key : {"params", "cache_hit", "queue_ms", "build_ms", "solve_ms"}) {
    EXPECT_TRUE(LogField(plans[0], key).has_value()) << key << " missing: " << plans[0];
  }
  EXPECT_EQ(LogField(plans[1], "request_id"), no_id.initial_request_id) << plans[1];
  const std::vector<std::string> gets = server.RequestLines("GetMesh");
  ASSERT_EQ(gets.size(), 1u) << server.Log();
  EXPECT_EQ(LogField(gets[0], "request_id"), "client-req-43") << gets[0];
  EXPECT_EQ(LogField(gets[0], "status"), "NOT_FOUND") << gets[0];
  // EvaluateGrasp logs the digest of its effective quality parameters.
  for (bool spelt_out : {false, true}) {
    v1::EvaluateGraspRequest evaluate;
    const v1::Grasp best = ResultOf(planned).best();
    for (int i = 0; i < best.contacts_normalized_size(); ++i) {
      *evaluate.mutable_points()->add_positions() = best.contacts_normalized(i);
      *evaluate.mutable_points()->add_normals() = best.normals(i);
    }
    if (spelt_out) evaluate.mutable_parameters()->set_mu(1.0);
    grpc::ClientContext context;
    SetDeadline(&context);
    v1::EvaluateGraspResponse scored;
    ASSERT_TRUE(server.stub().EvaluateGrasp(&context, evaluate, &scored).ok());
  }
  const std::vector<std::string> evaluations = server.RequestLines("EvaluateGrasp");
  ASSERT_EQ(evaluations.size(), 2u) << server.Log();
  EXPECT_EQ(LogField(evaluations[0], "params").value_or("").size(), kParamsDigestLength)
      << evaluations[0];
  EXPECT_EQ(LogField(evaluations[0], "params"), LogField(evaluations[1], "params"));
  EXPECT_EQ(LogField(evaluations[0], "contacts"), "points:3") << evaluations[0];
  EXPECT_NE(LogField(evaluations[0], "params"), LogField(plans[0], "params"));

  // Nothing of the mesh file itself: its first vertex record is not in the log.
  EXPECT_FALSE(absl::StrContains(server.Log(), "0.348799")) << server.Log();
}

}  // namespace
}  // namespace graspd::server
