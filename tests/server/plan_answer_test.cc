// The answer graspd gives (issues 11, 12; the server in-process, tests/in_process_graspd.h): reach
// modes, work caps, budget planning and its streamed best updates, soft-finger contacts, and the
// request values it refuses.
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/in_process_graspd.h"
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
    ASSERT_TRUE(server_.Start());  // 2 workers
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

  grpc::Status Evaluate(const v1::EvaluateGraspRequest& request,
                        v1::EvaluateGraspResponse* response) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    return stub_->EvaluateGrasp(&context, request, response);
  }

  graspd::testing::InProcessGraspd server_;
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

TEST_F(PlanAnswerTest, TwoSoftFingersPlanAForceClosedPinchThatPointContactsCannotHold) {
  v1::PlanRequest request = Request();
  request.mutable_parameters()->set_contacts(2);
  request.mutable_parameters()->set_contact_model(v1::CONTACT_MODEL_SOFT_FINGER);
  request.mutable_parameters()->set_torsional_friction(0.05);
  const Streamed plan = Plan(request);
  ASSERT_TRUE(plan.status.ok()) << plan.status.error_message();
  const v1::Grasp& best = plan.result().best();
  ASSERT_EQ(best.faces_size(), 2);
  EXPECT_TRUE(best.force_closed());
  EXPECT_TRUE(best.reachable());

  // EvaluateGrasp with the same contact model reproduces Q; with point contacts it is 0.
  v1::EvaluateGraspRequest evaluate;
  evaluate.mutable_faces()->set_mesh_id(mesh_id_);
  for (int32_t face : best.faces()) evaluate.mutable_faces()->add_faces(face);
  evaluate.mutable_parameters()->set_contact_model(v1::CONTACT_MODEL_SOFT_FINGER);
  v1::EvaluateGraspResponse soft;
  ASSERT_TRUE(Evaluate(evaluate, &soft).ok());
  EXPECT_NEAR(soft.grasp().q(), best.q(), 1e-12);  // gamma unset: the same default 0.05
  evaluate.mutable_parameters()->clear_contact_model();
  v1::EvaluateGraspResponse point;
  ASSERT_TRUE(Evaluate(evaluate, &point).ok());
  EXPECT_EQ(point.grasp().q(), 0.0);
  EXPECT_FALSE(point.grasp().force_closed());
}

TEST_F(PlanAnswerTest, BadContactModelsAndGammasAreInvalidArgumentsOnPlanAndEvaluate) {
  struct Case {
    std::string names;  // the message must name it
    int contact_model;
    std::optional<double> gamma;
  };
  const std::vector<Case> cases = {
      {"contact_model = 99", 99, std::nullopt},
      {"CONTACT_MODEL_SOFT_FINGER", v1::CONTACT_MODEL_POINT, 0.1},  // gamma without soft fingers
      {"CONTACT_MODEL_SOFT_FINGER", v1::CONTACT_MODEL_UNSPECIFIED, 0.1},
      {"from 0 to 1", v1::CONTACT_MODEL_SOFT_FINGER, 1.5},
      {"from 0 to 1", v1::CONTACT_MODEL_SOFT_FINGER, -0.01},
  };
  for (const Case& c : cases) {
    v1::PlanRequest plan = Request();
    plan.mutable_parameters()->set_contact_model(static_cast<v1::ContactModel>(c.contact_model));
    if (c.gamma) plan.mutable_parameters()->set_torsional_friction(*c.gamma);
    const Streamed planned = Plan(plan);
    EXPECT_EQ(planned.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.names;
    EXPECT_NE(planned.status.error_message().find(c.names), std::string::npos)
        << c.names << ": " << planned.status.error_message();

    v1::EvaluateGraspRequest evaluate;
    evaluate.mutable_faces()->set_mesh_id(mesh_id_);
    evaluate.mutable_faces()->add_faces(1);
    evaluate.mutable_faces()->add_faces(2);
    evaluate.mutable_parameters()->set_contact_model(
        static_cast<v1::ContactModel>(c.contact_model));
    if (c.gamma) evaluate.mutable_parameters()->set_torsional_friction(*c.gamma);
    v1::EvaluateGraspResponse ignored;
    const grpc::Status status = Evaluate(evaluate, &ignored);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.names;
    EXPECT_NE(status.error_message().find(c.names), std::string::npos)
        << c.names << ": " << status.error_message();
  }
}

// A format outside the enum used to be taken as "detect it"; now it is the caller's error.
TEST_F(PlanAnswerTest, AMeshFormatOutsideTheEnumIsAnInvalidArgumentOnUploadAndInlinePlans) {
  const std::string bytes =
      graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/cube.obj"));
  v1::UploadMeshResponse ignored;
  const grpc::Status upload = server::testing::UploadThroughStub(
      *stub_, bytes, "cube.obj", &ignored, std::nullopt, static_cast<v1::MeshFormat>(99));
  EXPECT_EQ(upload.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(upload.error_message().find("format = 99 is not a MeshFormat"), std::string::npos)
      << upload.error_message();

  v1::PlanRequest inline_plan;
  inline_plan.mutable_inline_mesh()->set_data(bytes);
  inline_plan.mutable_inline_mesh()->set_format(static_cast<v1::MeshFormat>(99));
  const Streamed plan = Plan(inline_plan);
  EXPECT_EQ(plan.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(plan.status.error_message().find("format = 99"), std::string::npos)
      << plan.status.error_message();
  inline_plan.mutable_inline_mesh()->set_format(v1::MESH_FORMAT_OBJ);
  EXPECT_TRUE(Plan(inline_plan).status.ok());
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
