// Fair scheduling in graspd (issue 13; the server in-process, tests/in_process_graspd.h): a
// 1-restart plan arriving while a 10,000-restart plan holds every worker is answered while the big
// plan still runs, instead of after it, and the big plan goes on.
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/in_process_graspd.h"
#include "tests/server/stub_upload.h"
#include "tests/test_support.h"

namespace graspd::server {
namespace {

v1::PlanRequest PlanOn(const std::string& mesh_id, int restarts, uint64_t seed) {
  v1::PlanRequest request;
  request.set_mesh_id(mesh_id);
  request.set_restarts(restarts);
  request.set_seed(seed);
  request.mutable_parameters()->set_reach_bound(0.133);
  return request;
}

TEST(FairSchedulingTest, ASmallPlanBehindATenThousandRestartPlanIsAnsweredWhileItRuns) {
  graspd::testing::InProcessGraspd server;
  GraspdServerOptions options = graspd::testing::InProcessGraspd::DefaultOptions();
  options.workers = 2;
  options.queue = 4;
  ASSERT_TRUE(server.Start(options));
  auto stub = v1::GraspPlanner::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(testing::UploadThroughStub(
                  *stub,
                  graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/spot.obj")),
                  "spot.obj", &uploaded)
                  .ok());
  const std::string id = uploaded.mesh_id();

  // The big plan: level updates of many runs stream while it holds both workers (its caller
  // and one helper).
  grpc::ClientContext big_context;
  big_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(240));
  auto big = stub->Plan(&big_context, PlanOn(id, 10'000, 1));
  std::atomic<int> big_updates{0};
  std::atomic<bool> big_finished{false};
  std::thread big_reader([&] {
    v1::PlanResponse message;
    while (big->Read(&message)) {
      if (message.has_level_update()) ++big_updates;
      if (message.has_result()) big_finished = true;
    }
  });
  while (big_updates.load() < 50 && !big_finished.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_FALSE(big_finished.load());

  for (uint64_t seed = 1; seed <= 3; ++seed) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    auto small = stub->Plan(&context, PlanOn(id, 1, seed));
    v1::PlanResponse message;
    bool answered = false;
    while (small->Read(&message)) answered = answered || message.has_result();
    ASSERT_TRUE(small->Finish().ok());
    EXPECT_TRUE(answered);
    // Answered while the big plan still runs: before, it waited for all 10,000 restarts.
    EXPECT_FALSE(big_finished.load()) << "the small plan " << seed << " waited for the big one";
  }
  // The big plan goes on (that it takes its worker back: PoolExecutorTest in
  // worker_pool_test.cc).
  const int before = big_updates.load();
  while (big_updates.load() < before + 50 && !big_finished.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(big_finished.load());
  big_context.TryCancel();
  big_reader.join();
  EXPECT_EQ(big->Finish().error_code(), grpc::StatusCode::CANCELLED);
}

}  // namespace
}  // namespace graspd::server
