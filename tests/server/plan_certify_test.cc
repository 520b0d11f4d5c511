// PlanRequest.certify against graspd (in-process, tests/in_process_graspd.h): the streamed bound
// updates and the result's optimality, exact certification of two soft fingers, the budget's
// monotonicity and validation, certify after budget planning, and a cancelled certification freeing
// its worker.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/in_process_graspd.h"
#include "tests/server/stub_upload.h"
#include "tests/test_support.h"

namespace graspd::server {
namespace {

using Clock = std::chrono::steady_clock;

struct PlanOutcome {
  grpc::Status status;
  std::vector<v1::PlanResponse> messages;
  std::vector<v1::BoundUpdate> bounds;
  v1::PlanResult result;
};

class PlanCertifyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(server_.Start());  // 2 workers
    stub_ = v1::GraspPlanner::NewStub(
        grpc::CreateChannel(server_.address(), grpc::InsecureChannelCredentials()));
  }

  std::string UploadMesh(const std::string& name) {
    v1::UploadMeshResponse uploaded;
    const grpc::Status status = testing::UploadThroughStub(
        *stub_, graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/" + name)),
        name, &uploaded, std::nullopt);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return uploaded.mesh_id();
  }

  PlanOutcome Plan(const v1::PlanRequest& request) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    PlanOutcome outcome;
    auto reader = stub_->Plan(&context, request);
    v1::PlanResponse message;
    while (reader->Read(&message)) {
      if (message.has_bound_update()) outcome.bounds.push_back(message.bound_update());
      if (message.has_result()) outcome.result = message.result();
      outcome.messages.push_back(message);
    }
    outcome.status = reader->Finish();
    return outcome;
  }

  graspd::testing::InProcessGraspd server_;
  std::unique_ptr<v1::GraspPlanner::Stub> stub_;
};

v1::PlanRequest CertifiedPlan(const std::string& mesh_id, int64_t nodes) {
  v1::PlanRequest request;
  request.set_mesh_id(mesh_id);
  request.set_seed(1);
  request.mutable_parameters()->set_reach_bound(0.133);
  request.mutable_certify()->set_nodes(nodes);
  return request;
}

TEST_F(PlanCertifyTest, ACertifiedPlanStreamsTighteningBoundsAndReportsTheLastOne) {
  const std::string id = UploadMesh("fandisk.obj");
  const PlanOutcome outcome = Plan(CertifiedPlan(id, 2000));
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_TRUE(outcome.messages.back().has_result());
  const v1::PlanResult& result = outcome.result;
  ASSERT_TRUE(result.has_optimality());
  const v1::Optimality& o = result.optimality();
  ASSERT_TRUE(result.best().reachable());
  EXPECT_GE(o.upper_bound(), result.best().q());
  EXPECT_GE(o.gap(), 0.0);
  EXPECT_LE(o.gap(), 1.0);
  EXPECT_NEAR(o.gap(), (o.upper_bound() - result.best().q()) / o.upper_bound(), 1e-12);
  EXPECT_EQ(o.nodes(), 2000);  // fandisk's three point contacts do not close in 2000 nodes
  EXPECT_FALSE(o.exact());
  EXPECT_GT(o.evaluations(), 0);
  // The bound updates come after every level update, tighten, and end on the result's.
  ASSERT_FALSE(outcome.bounds.empty());
  bool seen_bound = false;
  for (const v1::PlanResponse& m : outcome.messages) {
    if (m.has_bound_update()) seen_bound = true;
    if (m.has_level_update()) {
      EXPECT_FALSE(seen_bound) << "a level update after a bound update";
    }
  }
  for (size_t i = 1; i < outcome.bounds.size(); ++i) {
    EXPECT_LE(outcome.bounds[i].upper_bound(), outcome.bounds[i - 1].upper_bound()) << i;
  }
  EXPECT_EQ(outcome.bounds.back().upper_bound(), o.upper_bound());
  EXPECT_EQ(outcome.bounds.back().nodes(), o.nodes());
  EXPECT_EQ(outcome.bounds.back().gap(), o.gap());
  // The answer is the planner's unless the search beat it.
  if (!o.from_certificate()) {
    EXPECT_EQ(result.best().q(), result.runs(result.best_run()).final_grasp().q());
  } else {
    EXPECT_GT(result.best().q(), result.runs(result.best_run()).final_grasp().q());
  }
  // Without certify: no optimality and no bound updates.
  v1::PlanRequest plain = CertifiedPlan(id, 0);
  plain.clear_certify();
  const PlanOutcome uncertified = Plan(plain);
  ASSERT_TRUE(uncertified.status.ok());
  EXPECT_FALSE(uncertified.result.has_optimality());
  EXPECT_TRUE(uncertified.bounds.empty());
}

TEST(PlanCertifyLogTest, ThePlanLogLineSaysWhatWasCertifiedAndTheGap) {
  graspd::testing::InProcessGraspd server;
  server::GraspdServerOptions options = graspd::testing::InProcessGraspd::DefaultOptions();
  options.workers = 1;
  ASSERT_TRUE(server.Start(options, /*capture_log=*/true));
  auto stub = v1::GraspPlanner::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  v1::UploadMeshResponse uploaded;
  ASSERT_TRUE(testing::UploadThroughStub(*stub,
                                         graspd::testing::ReadFileOrDie(
                                             graspd::testing::TestDataPath("meshes/fandisk.obj")),
                                         "fandisk.obj", &uploaded, std::nullopt)
                  .ok());
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto reader = stub->Plan(&context, CertifiedPlan(uploaded.mesh_id(), 300));
  v1::PlanResponse message;
  while (reader->Read(&message)) {
  }
  ASSERT_TRUE(reader->Finish().ok());
  bool logged = false;
  for (absl::string_view line : absl::StrSplit(server.Log(), '\n')) {
    if (!absl::StartsWith(line, "graspd rpc=Plan ")) continue;
    logged = true;
    EXPECT_TRUE(absl::StrContains(line, " certify=0s/300nodes ")) << line;
    EXPECT_TRUE(absl::StrContains(line, " certify_ms=")) << line;
    EXPECT_TRUE(absl::StrContains(line, " gap=0.")) << line;
  }
  EXPECT_TRUE(logged);
}

TEST_F(PlanCertifyTest, ABiggerNodeBudgetNeverGivesALooserBound) {
  const std::string id = UploadMesh("fandisk.obj");
  double previous = 0.0;
  for (int64_t nodes : {500, 2000, 8000}) {
    const PlanOutcome outcome = Plan(CertifiedPlan(id, nodes));
    ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
    const double bound = outcome.result.optimality().upper_bound();
    EXPECT_GT(bound, 0.0);
    if (previous > 0) {
      EXPECT_LE(bound, previous) << nodes;
    }
    previous = bound;
  }
}

TEST_F(PlanCertifyTest, TwoSoftFingersOnSpotAtSmallReachAreCertifiedOptimal) {
  const std::string id = UploadMesh("spot.obj");
  v1::PlanRequest request = CertifiedPlan(id, 0);
  request.mutable_parameters()->set_contacts(2);
  request.mutable_parameters()->set_contact_model(v1::CONTACT_MODEL_SOFT_FINGER);
  request.mutable_certify()->set_seconds(60);  // closes in ~3 s (bench/README.md)
  const PlanOutcome outcome = Plan(request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  const v1::Optimality& o = outcome.result.optimality();
  EXPECT_TRUE(o.exact());
  EXPECT_NEAR(o.upper_bound(), outcome.result.best().q(), 1e-12);
  EXPECT_NEAR(o.gap(), 0.0, 1e-9);
  EXPECT_TRUE(outcome.result.best().reachable());
  EXPECT_TRUE(outcome.result.best().force_closed());
  // A full level-0 grasp, whichever run found it.
  EXPECT_EQ(outcome.result.best().level(), 0);
  EXPECT_EQ(outcome.result.best().faces_size(), 2);
  EXPECT_EQ(outcome.result.best().contacts_original_size(), 2);
  EXPECT_EQ(outcome.result.best().normals_size(), 2);
}

TEST_F(PlanCertifyTest, CertifyValuesOutOfRangeAreInvalidArgumentNamingTheField) {
  const std::string id = UploadMesh("fandisk.obj");
  struct Case {
    double seconds;
    int64_t nodes;
    std::string field;
  };
  for (const Case& c : {Case{-1, 0, "certify.seconds"}, Case{601, 0, "certify.seconds"},
                        Case{0, -5, "certify.nodes"}, Case{1, 2'000'000'000, "certify.nodes"}}) {
    v1::PlanRequest request = CertifiedPlan(id, c.nodes);
    request.mutable_certify()->set_seconds(c.seconds);
    const PlanOutcome outcome = Plan(request);
    EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.field;
    EXPECT_TRUE(absl::StrContains(outcome.status.error_message(), c.field))
        << outcome.status.error_message();
    EXPECT_TRUE(outcome.messages.empty());  // checked before any work
  }
}

TEST_F(PlanCertifyTest, CertifyAfterBudgetPlanningCertifiesTheBudgetsAnswer) {
  const std::string id = UploadMesh("fandisk.obj");
  v1::PlanRequest request = CertifiedPlan(id, 1000);
  request.mutable_budget()->set_evaluations(3000);
  const PlanOutcome outcome = Plan(request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_TRUE(outcome.result.has_budget());
  ASSERT_TRUE(outcome.result.has_optimality());
  int best_updates = 0;
  double last_best_q = 0.0;
  for (const v1::PlanResponse& m : outcome.messages) {
    if (m.has_best_update()) {
      ++best_updates;
      last_best_q = m.best_update().grasp().q();
    }
  }
  EXPECT_GT(best_updates, 0);
  EXPECT_GE(outcome.result.best().q(), last_best_q);
  EXPECT_GE(outcome.result.optimality().upper_bound(), outcome.result.best().q());
  EXPECT_FALSE(outcome.bounds.empty());
}

TEST_F(PlanCertifyTest, ACancelledCertificationStopsAndFreesItsWorker) {
  const std::string id = UploadMesh("spot.obj");
  v1::PlanRequest request = CertifiedPlan(id, 0);
  request.mutable_parameters()->set_reach_bound(0.5);  // never closes: minutes of work
  request.mutable_certify()->set_seconds(600);
  for (int call = 0; call < 2; ++call) {  // both workers
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    auto reader = stub_->Plan(&context, request);
    v1::PlanResponse message;
    bool certifying = false;
    while (reader->Read(&message)) {
      if (message.has_bound_update()) {
        certifying = true;
        break;
      }
    }
    ASSERT_TRUE(certifying);
    context.TryCancel();
    while (reader->Read(&message)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  // The workers are free again: a certified plan with a small budget runs at once.
  const auto start = Clock::now();
  const PlanOutcome outcome = Plan(CertifiedPlan(id, 200));
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(10));
}

TEST_F(PlanCertifyTest, ADeadlineDuringCertificationEndsTheCallWithDeadlineExceeded) {
  const std::string id = UploadMesh("spot.obj");
  v1::PlanRequest request = CertifiedPlan(id, 0);
  request.mutable_parameters()->set_reach_bound(0.5);
  request.mutable_certify()->set_seconds(600);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(3));
  auto reader = stub_->Plan(&context, request);
  v1::PlanResponse message;
  bool result = false;
  while (reader->Read(&message)) result = result || message.has_result();
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_FALSE(result);
}

}  // namespace
}  // namespace graspd::server
