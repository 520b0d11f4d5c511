// The answer a real graspd gives (issue 11): reach modes, work caps, budget planning and its
// streamed best updates, and the request values it refuses.
#include <chrono>
#include <string>
#include <vector>

#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/graspd_process.h"
#include "tests/server/stub_upload.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

struct Streamed {
  grpc::Status status;
  std::vector<v1::PlanResponse> messages;
  const v1::PlanResult& result() const { return messages.back().result(); }
};

class PlanAnswerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(server_.Start({"--workers", "2"}));
    stub_ = v1::GraspPlanner::NewStub(
        grpc::CreateChannel(server_.address(), grpc::InsecureChannelCredentials()));
    v1::UploadMeshResponse uploaded;
    const grpc::Status status = server::testing::UploadThroughStub(
        *stub_, graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/spot.obj")),
        "spot.obj", &uploaded);
    ASSERT_TRUE(status.ok()) << status.error_message();
    mesh_id_ = uploaded.mesh_id();
  }

  v1::PlanRequest Request() const {
    v1::PlanRequest request;
    request.set_mesh_id(mesh_id_);
    request.set_seed(5);
    return request;
  }

  Streamed Plan(const v1::PlanRequest& request) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    Streamed out;
    auto reader = stub_->Plan(&context, request);
    v1::PlanResponse message;
    while (reader->Read(&message)) out.messages.push_back(message);
    out.status = reader->Finish();
    if (out.status.ok()) {
      EXPECT_TRUE(!out.messages.empty() && out.messages.back().has_result());
    }
    return out;
  }

  graspd::testing::GraspdProcess server_;
  std::unique_ptr<v1::GraspPlanner::Stub> stub_;
  std::string mesh_id_;
};

TEST_F(PlanAnswerTest, StrictIsTheDefaultAndEveryGraspSaysWhetherItIsReachable) {
  v1::PlanRequest request = Request();
  request.mutable_parameters()->set_reach_bound(0.133);
  request.set_restarts(4);
  const Streamed plan = Plan(request);
  ASSERT_TRUE(plan.status.ok()) << plan.status.error_message();
  const v1::PlanResult& result = plan.result();
  EXPECT_TRUE(result.best().reachable());
  EXPECT_LE(result.best().reachability(), 0.133);
  EXPECT_TRUE(result.warning().empty());
  for (const v1::RunResult& run : result.runs()) {
    EXPECT_EQ(run.final_grasp().reachable(), run.final_grasp().reachability() <= 0.133);
    EXPECT_EQ(run.start(), v1::INIT_METHOD_RANDOM);
  }

  // No grasp of three faces has R <= 1e-6: strict says so; paper answers without a warning.
  request.mutable_parameters()->set_reach_bound(1e-6);
  request.set_restarts(1);
  const Streamed none = Plan(request);
  ASSERT_TRUE(none.status.ok()) << none.status.error_message();
  EXPECT_FALSE(none.result().best().reachable());
  EXPECT_NE(none.result().warning().find("no reachable grasp"), std::string::npos);
  request.mutable_parameters()->set_reach_mode(v1::REACH_MODE_PAPER);
  const Streamed paper = Plan(request);
  ASSERT_TRUE(paper.status.ok()) << paper.status.error_message();
  EXPECT_TRUE(paper.result().warning().empty());
}

TEST_F(PlanAnswerTest, EightContactsPlanAndAWorkCapIsAnInvalidArgumentNamingItself) {
  v1::PlanRequest request = Request();
  request.mutable_parameters()->set_contacts(8);
  const Streamed eight = Plan(request);
  ASSERT_TRUE(eight.status.ok()) << eight.status.error_message();
  EXPECT_EQ(eight.result().best().faces_size(), 8);
  EXPECT_TRUE(eight.result().best().force_closed());

  request.mutable_parameters()->set_max_moved_contacts(8);  // the full product: |N|^8
  const Streamed capped = Plan(request);
  EXPECT_EQ(capped.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(capped.status.error_message().find("max_candidates_per_step"), std::string::npos);
}

TEST_F(PlanAnswerTest, ValuesOutsideTheEnumsAndBadBudgetsAreInvalidArguments) {
  std::vector<std::pair<std::string, v1::PlanRequest>> cases;
  v1::PlanRequest r = Request();
  r.mutable_parameters()->set_reach_mode(static_cast<v1::ReachMode>(99));
  cases.emplace_back("reach_mode", r);
  r = Request();
  r.set_init_method(static_cast<v1::InitMethod>(99));
  cases.emplace_back("init_method", r);
  r = Request();
  r.set_init_method(v1::INIT_METHOD_POLISH);
  cases.emplace_back("POLISH", r);
  r = Request();
  r.mutable_parameters()->set_max_moved_contacts(9);
  cases.emplace_back("max_moved_contacts", r);
  r = Request();
  r.mutable_budget();  // neither field
  cases.emplace_back("budget", r);
  r = Request();
  r.mutable_budget()->set_seconds(-1);
  cases.emplace_back("seconds", r);
  r = Request();
  r.mutable_budget()->set_evaluations(1000);
  r.set_restarts(3);
  cases.emplace_back("restarts", r);
  r = Request();
  r.mutable_budget()->set_evaluations(1000);
  r.set_init_method(v1::INIT_METHOD_KMEANS);  // COARSE_BEST is the budget's own: allowed
  cases.emplace_back("starts", r);
  for (const auto& [names, request] : cases) {
    const Streamed plan = Plan(request);
    EXPECT_EQ(plan.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << names;
    EXPECT_NE(plan.status.error_message().find(names), std::string::npos)
        << names << ": " << plan.status.error_message();
  }
}

TEST_F(PlanAnswerTest, ABudgetStreamsEachNewBestAndAnEvaluationBudgetIsReproducible) {
  v1::PlanRequest request = Request();
  request.mutable_parameters()->set_reach_bound(0.133);
  request.mutable_budget()->set_evaluations(5000);
  const Streamed first = Plan(request);
  ASSERT_TRUE(first.status.ok()) << first.status.error_message();
  std::vector<v1::BestUpdate> bests;
  for (const v1::PlanResponse& m : first.messages) {
    if (m.has_best_update()) bests.push_back(m.best_update());
  }
  ASSERT_FALSE(bests.empty());
  for (size_t i = 1; i < bests.size(); ++i) {
    const v1::Grasp& a = bests[i - 1].grasp();
    const v1::Grasp& b = bests[i].grasp();
    // Strictly better: reachable first, then theta.
    EXPECT_TRUE((b.reachable() && !a.reachable()) ||
                (b.reachable() == a.reachable() && b.theta() > a.theta()));
    EXPECT_GE(bests[i].evaluations(), bests[i - 1].evaluations());
  }
  const v1::PlanResult& result = first.result();
  EXPECT_EQ(std::vector<int32_t>(bests.back().grasp().faces().begin(),
                                 bests.back().grasp().faces().end()),
            std::vector<int32_t>(result.best().faces().begin(), result.best().faces().end()));
  ASSERT_TRUE(result.has_budget());
  EXPECT_GE(result.budget().evaluations(), 5000);
  EXPECT_EQ(result.budget().runs(), result.runs_size());
  EXPECT_EQ(result.runs(0).start(), v1::INIT_METHOD_COARSE_BEST);
  EXPECT_TRUE(result.best().reachable());

  const Streamed second = Plan(request);
  ASSERT_TRUE(second.status.ok()) << second.status.error_message();
  EXPECT_EQ(second.result().best().SerializeAsString(), result.best().SerializeAsString());
  EXPECT_EQ(second.result().budget().evaluations(), result.budget().evaluations());

  // A time budget ends with an answer, a deadline far beyond it.
  v1::PlanRequest timed = Request();
  timed.mutable_budget()->set_seconds(0.3);
  const Streamed quick = Plan(timed);
  ASSERT_TRUE(quick.status.ok()) << quick.status.error_message();
  EXPECT_GT(quick.result().budget().runs(), 0);
  EXPECT_GT(quick.result().best().q(), 0.0);
}

}  // namespace
}  // namespace graspd
