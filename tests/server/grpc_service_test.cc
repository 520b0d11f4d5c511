// Integration test of the graspd binary: starts the real server on a free 127.0.0.1 port and
// talks to it through the generated C++ stub. Every wait is bounded; the child is killed when
// a test ends without having stopped it.
#include <signal.h>
#include <spawn.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/hierarchy/mesh_hierarchy.h"
#include "core/mesh/mesh_loader.h"
#include "core/search/executor.h"
#include "core/search/restarts.h"
#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "server/content_hash.h"
#include "tests/test_support.h"

extern char** environ;

namespace graspd::server {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::chrono::seconds kStartTimeout{10};
constexpr std::chrono::seconds kExitTimeout{10};
constexpr std::chrono::seconds kCallTimeout{60};
constexpr size_t kChunkBytes = 64 << 10;
constexpr int kSpotFaces = 5856;

std::string SpotBytes() {
  return graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/spot.obj"));
}

void SetDeadline(grpc::ClientContext* context) {
  context->set_deadline(std::chrono::system_clock::now() + kCallTimeout);
}

// The graspd process of one test.
class ServerProcess {
 public:
  ServerProcess() = default;
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;
  ~ServerProcess() { Kill(); }

  // Starts graspd and waits for its port file. False (with a message) on failure.
  ::testing::AssertionResult Start(const std::vector<std::string>& extra_args = {}) {
    static int counter = 0;
    port_file_ = ::testing::TempDir() + "graspd_port_" + std::to_string(getpid()) + "_" +
                 std::to_string(counter++);
    std::remove(port_file_.c_str());
    std::vector<std::string> args = {
        GRASPD_BINARY, "--address", "127.0.0.1:0", "--port_file", port_file_, "--workers", "2"};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
      pid_ = -1;
      return ::testing::AssertionFailure() << "cannot start " << GRASPD_BINARY;
    }
    const auto deadline = Clock::now() + kStartTimeout;
    while (Clock::now() < deadline) {
      std::ifstream in(port_file_);
      if (in >> port_ && port_ > 0) {
        channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(port_),
                                       grpc::InsecureChannelCredentials());
        stub_ = v1::GraspPlanner::NewStub(channel_);
        return ::testing::AssertionSuccess();
      }
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return ::testing::AssertionFailure() << "graspd exited during start-up";
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return ::testing::AssertionFailure() << "no port file after " << kStartTimeout.count() << " s";
  }

  // Sends `signal` and waits (bounded) for the exit; the wait status, or -1 on timeout.
  int SignalAndWait(int signal) {
    if (pid_ <= 0) return -1;
    kill(pid_, signal);
    const auto deadline = Clock::now() + kExitTimeout;
    while (Clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return status;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }

  void Kill() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    std::remove(port_file_.c_str());
  }

  v1::GraspPlanner::Stub& stub() { return *stub_; }

 private:
  pid_t pid_ = -1;
  std::string port_file_;
  int port_ = 0;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::GraspPlanner::Stub> stub_;
};

grpc::Status Upload(v1::GraspPlanner::Stub& stub, const std::string& bytes,
                    const std::string& file_name, v1::UploadMeshResponse* response) {
  grpc::ClientContext context;
  SetDeadline(&context);
  std::unique_ptr<grpc::ClientWriter<v1::UploadMeshRequest>> writer =
      stub.UploadMesh(&context, response);
  v1::UploadMeshRequest request;
  request.mutable_metadata()->set_file_name(file_name);
  request.mutable_metadata()->set_total_bytes(static_cast<int64_t>(bytes.size()));
  bool ok = writer->Write(request);
  for (size_t offset = 0; ok && offset < bytes.size(); offset += kChunkBytes) {
    request.set_chunk(bytes.substr(offset, kChunkBytes));
    ok = writer->Write(request);
  }
  writer->WritesDone();
  return writer->Finish();
}

struct PlanOutcome {
  grpc::Status status;
  std::vector<v1::PlanResponse> messages;
};

PlanOutcome Plan(v1::GraspPlanner::Stub& stub, const v1::PlanRequest& request) {
  grpc::ClientContext context;
  SetDeadline(&context);
  PlanOutcome outcome;
  std::unique_ptr<grpc::ClientReader<v1::PlanResponse>> reader = stub.Plan(&context, request);
  v1::PlanResponse message;
  while (reader->Read(&message)) outcome.messages.push_back(message);
  outcome.status = reader->Finish();
  return outcome;
}

std::vector<int32_t> Faces(const v1::Grasp& grasp) {
  return {grasp.faces().begin(), grasp.faces().end()};
}

class GrpcServiceTest : public ::testing::Test {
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
  ServerProcess server;
  ASSERT_TRUE(server.Start({"--max_upload_bytes", "1000"}));
  v1::UploadMeshResponse response;
  const grpc::Status status = Upload(server.stub(), SpotBytes(), "spot.obj", &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(status.error_message().find("1000"), std::string::npos) << status.error_message();
}

TEST(GrpcServiceLimitsTest, AFullQueueIsResourceExhaustedAtOnce) {
  ServerProcess server;
  ASSERT_TRUE(server.Start({"--workers", "1", "--queue", "0"}));
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(Upload(server.stub(), SpotBytes(), "spot.obj", &uploaded).ok());
  v1::PlanRequest request;
  request.set_mesh_id(uploaded.mesh_id());
  request.set_restarts(10000);  // keeps the only worker busy
  grpc::ClientContext busy_context;
  SetDeadline(&busy_context);
  auto busy = server.stub().Plan(&busy_context, request);
  v1::PlanResponse message;
  ASSERT_TRUE(busy->Read(&message));  // the worker is solving

  request.set_restarts(1);
  const auto start = Clock::now();
  const PlanOutcome refused = Plan(server.stub(), request);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused.status.error_message().find("retry"), std::string::npos)
      << refused.status.error_message();
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(2));  // refused at once, not queued

  busy_context.TryCancel();
  while (busy->Read(&message)) {
  }
  EXPECT_EQ(busy->Finish().error_code(), grpc::StatusCode::CANCELLED);
}

TEST_F(GrpcServiceTest, SigtermStopsTheServerWithExitCodeZero) {
  {
    v1::GetMeshRequest request;
    request.set_mesh_id("unknown");
    v1::GetMeshResponse response;
    grpc::ClientContext context;
    SetDeadline(&context);
    EXPECT_EQ(server_.stub().GetMesh(&context, request, &response).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  // The channel stays connected, as a real client's would (gRPC's graceful GOAWAY then takes
  // about 5 s of the drain).
  const int status = server_.SignalAndWait(SIGTERM);
  ASSERT_NE(status, -1) << "graspd did not exit within " << kExitTimeout.count() << " s";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace graspd::server
