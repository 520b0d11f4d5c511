// The C++ client library against a real graspd process: transparent (re-)upload, streaming,
// scoring, health, and the errors a caller sees.
#include "client/graspd_client/graspd_client.h"

#include <signal.h>
#include <sys/wait.h>

#include <string>
#include <vector>

#include "client/graspd_client/conversions.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/mesh/mesh_loader.h"
#include "core/search/executor.h"
#include "core/search/restarts.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/graspd_process.h"
#include "tests/test_support.h"

namespace graspd::client {
namespace {

using ::graspd::testing::GraspdProcess;
using ::testing::HasSubstr;

MeshSource Spot() {
  absl::StatusOr<MeshSource> mesh =
      MeshSource::FromFile(graspd::testing::TestDataPath("meshes/spot.obj"));
  EXPECT_TRUE(mesh.ok()) << mesh.status();
  return *mesh;
}

std::vector<int32_t> Faces(const v1::Grasp& grasp) {
  return {grasp.faces().begin(), grasp.faces().end()};
}

v1::PlanRequest SeededRequest(uint64_t seed, int restarts) {
  v1::PlanRequest request;
  request.set_seed(seed);
  request.set_restarts(restarts);
  request.mutable_parameters()->set_reach_bound(0.3);
  return request;
}

class GraspdClientTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(server_.Start({"--workers", "2"})); }
  GraspdProcess server_;
};

TEST_F(GraspdClientTest, PlansAMeshTheServerLacksByUploadingItOnce) {
  GraspdClient client(server_.address());
  const MeshSource mesh = Spot();
  std::vector<v1::LevelUpdate> seen;
  absl::StatusOr<PlanOutcome> first =
      client.Plan(mesh, SeededRequest(5, 2), [&](const v1::LevelUpdate& u) { seen.push_back(u); });
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_TRUE(first->uploaded);
  EXPECT_EQ(first->result.mesh_id(), mesh.id());
  EXPECT_FALSE(first->result.hierarchy_from_cache());
  const int num_levels = first->result.level_faces_size();
  ASSERT_GE(num_levels, 2);
  // The callback saw exactly what the outcome lists: one update per level per run.
  ASSERT_EQ(seen.size(), static_cast<size_t>(2 * num_levels));
  ASSERT_EQ(first->updates.size(), seen.size());
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(Faces(seen[i].grasp()), Faces(first->updates[i].grasp())) << i;
  }

  absl::StatusOr<PlanOutcome> second = client.Plan(mesh, SeededRequest(5, 2));
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_FALSE(second->uploaded);
  EXPECT_TRUE(second->result.hierarchy_from_cache());
  EXPECT_EQ(Faces(second->result.best()), Faces(first->result.best()));
}

TEST_F(GraspdClientTest, TheFinalGraspIsTheCoreLibrarysForTheSameSeed) {
  GraspdClient client(server_.address());
  const MeshSource mesh = Spot();
  absl::StatusOr<PlanOutcome> plan = client.Plan(mesh, SeededRequest(11, 3));
  ASSERT_TRUE(plan.ok()) << plan.status();

  absl::StatusOr<LoadedMesh> loaded = LoadMeshFromBytes(mesh.bytes(), {.format = MeshFormat::kObj});
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  SolverParameters params;
  params.reach_bound = 0.3;
  absl::StatusOr<MeshHierarchy> hierarchy = MeshHierarchy::Build(
      loaded->mesh, {.coarsening_steps = params.coarsening_steps, .top_faces = params.top_faces});
  ASSERT_TRUE(hierarchy.ok()) << hierarchy.status();
  InlineExecutor executor;
  absl::StatusOr<RestartsResult> expected =
      RunRestarts(*hierarchy, params, {.seed = 11, .restarts = 3}, executor);
  ASSERT_TRUE(expected.ok()) << expected.status();

  EXPECT_EQ(plan->result.best_run(), expected->best_run);
  const GraspReport best = GraspReportFromProto(plan->result.best());
  EXPECT_EQ(best.faces, expected->best().final_grasp.faces);
  EXPECT_EQ(best.q, expected->best().final_grasp.q);
  EXPECT_EQ(best.theta, expected->best().final_grasp.theta);
  ASSERT_EQ(best.contacts_O.size(), expected->best().final_grasp.contacts_O.size());
  for (size_t i = 0; i < best.contacts_O.size(); ++i) {
    EXPECT_EQ(best.contacts_O[i], expected->best().final_grasp.contacts_O[i]) << i;
  }
}

TEST_F(GraspdClientTest, ACertifiedPlanStreamsItsBoundsAndReturnsTheOptimality) {
  GraspdClient client(server_.address());
  v1::PlanRequest request = SeededRequest(1, 1);
  request.mutable_certify()->set_nodes(2000);
  std::vector<v1::BoundUpdate> seen;
  absl::StatusOr<PlanOutcome> plan = client.Plan(
      Spot(), request, nullptr, nullptr, [&](const v1::BoundUpdate& b) { seen.push_back(b); });
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_TRUE(plan->result.has_optimality());
  const v1::Optimality& o = plan->result.optimality();
  EXPECT_GE(o.upper_bound(), plan->result.best().q());
  EXPECT_GE(o.gap(), 0.0);
  EXPECT_LE(o.gap(), 1.0);
  EXPECT_EQ(o.nodes(), 2000);
  ASSERT_FALSE(plan->bound_updates.empty());
  EXPECT_EQ(seen.size(), plan->bound_updates.size());
  for (size_t i = 1; i < seen.size(); ++i) {
    EXPECT_LE(seen[i].upper_bound(), seen[i - 1].upper_bound()) << i;
  }
  EXPECT_EQ(seen.back().upper_bound(), o.upper_bound());
}

TEST(GraspdClientRestartTest, ARestartedServerGetsTheMeshAgainWithoutTheCallerNoticing) {
  const MeshSource mesh = Spot();
  std::vector<int32_t> faces;
  for (int life = 0; life < 2; ++life) {
    GraspdProcess server;
    ASSERT_TRUE(server.Start({"--workers", "1"}));
    GraspdClient client(server.address());
    absl::StatusOr<PlanOutcome> plan = client.Plan(mesh, SeededRequest(2, 1));
    ASSERT_TRUE(plan.ok()) << plan.status();
    EXPECT_TRUE(plan->uploaded) << "life " << life;  // each new server starts empty
    if (life == 0) faces = Faces(plan->result.best());
    EXPECT_EQ(Faces(plan->result.best()), faces);
  }
}

TEST_F(GraspdClientTest, EvaluateUploadsIfNeededAndAgreesWithThePlan) {
  const MeshSource mesh = Spot();
  absl::StatusOr<PlanOutcome> plan;
  {
    GraspdClient planner(server_.address());
    plan = planner.Plan(mesh, SeededRequest(4, 1));
    ASSERT_TRUE(plan.ok()) << plan.status();
  }
  v1::GraspQualityParameters quality;
  quality.set_reach_bound(0.3);
  GraspdClient client(server_.address());
  absl::StatusOr<v1::Grasp> grasp = client.Evaluate(mesh, Faces(plan->result.best()), quality);
  ASSERT_TRUE(grasp.ok()) << grasp.status();
  EXPECT_EQ(grasp->q(), plan->result.best().q());
  EXPECT_EQ(grasp->reachability(), plan->result.best().reachability());
  EXPECT_EQ(grasp->theta(), plan->result.best().theta());

  // On a fresh server the mesh is uploaded first.
  GraspdProcess fresh;
  ASSERT_TRUE(fresh.Start({"--workers", "1"}));
  GraspdClient fresh_client(fresh.address());
  absl::StatusOr<v1::Grasp> again =
      fresh_client.Evaluate(mesh, Faces(plan->result.best()), quality);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->q(), grasp->q());
}

TEST_F(GraspdClientTest, ErrorsCarryTheServersCodeAndMessage) {
  GraspdClient client(server_.address());
  // An id that was never uploaded, sent as is: no retry.
  v1::PlanRequest request;
  request.set_mesh_id(std::string(64, '0'));
  absl::StatusOr<PlanOutcome> unknown = client.PlanAsIs(request);
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(unknown.status().message(), HasSubstr("upload"));

  v1::PlanRequest bad = SeededRequest(1, 1);
  bad.mutable_parameters()->set_contacts(0);
  absl::StatusOr<PlanOutcome> invalid = client.Plan(Spot(), bad);
  EXPECT_EQ(invalid.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(invalid.status().message(), HasSubstr("contacts"));

  absl::StatusOr<PlanOutcome> garbage =
      client.Plan(MeshSource("this is not a mesh", "garbage.obj"), SeededRequest(1, 1));
  EXPECT_EQ(garbage.status().code(), absl::StatusCode::kInvalidArgument);

  absl::StatusOr<v1::GetMeshResponse> info = client.GetMesh("not-an-id");
  EXPECT_FALSE(info.ok());
}

TEST(GraspdClientLimitsTest, AnUploadOverTheLimitSaysSo) {
  GraspdProcess server;
  ASSERT_TRUE(server.Start({"--workers", "1", "--max_upload_bytes", "1000"}));
  GraspdClient client(server.address(), {.chunk_bytes = 256});
  absl::StatusOr<v1::UploadMeshResponse> uploaded = client.Upload(Spot());
  EXPECT_EQ(uploaded.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(uploaded.status().message(), HasSubstr("1000"));
}

TEST(GraspdClientHealthTest, ServingWhileUpAndUnavailableOnceGone) {
  GraspdProcess server;
  ASSERT_TRUE(server.Start({"--workers", "1"}));
  GraspdClient client(server.address(), {.timeout = std::chrono::seconds(5)});
  absl::StatusOr<std::string> health = client.Health();
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_EQ(*health, "SERVING");
  EXPECT_EQ(client.Health("graspd.v1.GraspPlanner").value_or(""), "SERVING");

  const int status = server.SignalAndWait(SIGTERM);
  ASSERT_TRUE(WIFEXITED(status));
  absl::StatusOr<std::string> gone = client.Health();
  EXPECT_EQ(gone.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(gone.status().message(), HasSubstr(server.address()));
}

}  // namespace
}  // namespace graspd::client
