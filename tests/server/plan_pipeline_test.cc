// The Plan pipeline (server/plan_pipeline.h) without gRPC: a plan on a bundled mesh against
// the core library's own solve, inline meshes, unknown meshes and stopped plans.
#include "server/plan_pipeline.h"

#include <chrono>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "core/common/content_hash.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/mesh/mesh_loader.h"
#include "core/search/executor.h"
#include "core/search/restarts.h"
#include "gtest/gtest.h"
#include "tests/test_support.h"

namespace graspd::server {
namespace {

std::string SpotBytes() {
  return graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/spot.obj"));
}

// Everything a plan reports, kept for the test.
class RecordingObserver final : public PlanObserver {
 public:
  void OnUpdate(v1::PlanResponse message) override {
    absl::MutexLock lock(&mu_);
    updates_.push_back(std::move(message));
  }
  void SetMeshId(const std::string& id) override {
    absl::MutexLock lock(&mu_);
    mesh_id_ = id;
  }
  void AddLogField(std::string key, std::string value) override {
    absl::MutexLock lock(&mu_);
    fields_[std::move(key)] = std::move(value);
  }

  std::vector<v1::PlanResponse> updates() const {
    absl::MutexLock lock(&mu_);
    return updates_;
  }
  std::string mesh_id() const {
    absl::MutexLock lock(&mu_);
    return mesh_id_;
  }
  std::string field(const std::string& key) const {
    absl::MutexLock lock(&mu_);
    auto it = fields_.find(key);
    return it == fields_.end() ? "<unset>" : it->second;
  }

 private:
  mutable absl::Mutex mu_;
  std::vector<v1::PlanResponse> updates_ ABSL_GUARDED_BY(mu_);
  std::string mesh_id_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, std::string> fields_ ABSL_GUARDED_BY(mu_);
};

// The service's stores and pool, as graspd makes them, without a server.
class PlanPipelineTest : public ::testing::Test {
 protected:
  ~PlanPipelineTest() override { pool_.Shutdown(); }

  PlanServices services() {
    return {.meshes = meshes_,
            .hierarchies = hierarchies_,
            .pool = pool_,
            .hierarchy_keys = keys_,
            .stats = stats_,
            .drain = drain_};
  }
  std::shared_ptr<const MeshRecord> StoreSpot() {
    absl::StatusOr<MeshPutResult> put = meshes_.Put(SpotBytes(), MeshFormat::kObj);
    EXPECT_TRUE(put.ok()) << put.status();
    return put.ok() ? put->record : nullptr;
  }
  PlanJob JobOn(std::shared_ptr<const MeshRecord> record, uint64_t seed) {
    PlanJob job;
    job.record = std::move(record);
    job.restart_options.seed = seed;
    job.restart_options.restarts = 1;
    return job;
  }

  MeshStore meshes_;
  HierarchyCache hierarchies_{size_t{256} << 20};
  WorkerPool pool_{{.threads = 2, .queue_capacity = 4}};
  HierarchyKeys keys_;
  ServerStats stats_;
  DrainGate drain_;
};

std::vector<int32_t> Faces(const v1::Grasp& grasp) {
  return {grasp.faces().begin(), grasp.faces().end()};
}

TEST_F(PlanPipelineTest, APlanReportsEveryLevelTopFirstAndAnswersAsTheCoreLibrary) {
  std::shared_ptr<const MeshRecord> record = StoreSpot();
  ASSERT_NE(record, nullptr);
  PlanJob job = JobOn(record, 3);
  StopToken stop;
  RecordingObserver observer;
  absl::StatusOr<v1::PlanResponse> answer = RunPlan(services(), job, stop, observer);
  ASSERT_TRUE(answer.ok()) << answer.status();
  ASSERT_TRUE(answer->has_result());
  const v1::PlanResult& result = answer->result();

  // The same solve on the core library alone, on a hierarchy of the same mesh.
  const SolverParameters params;
  absl::StatusOr<MeshHierarchy> hierarchy = MeshHierarchy::Build(
      record->loaded.mesh,
      {.coarsening_steps = params.coarsening_steps, .top_faces = params.top_faces});
  ASSERT_TRUE(hierarchy.ok()) << hierarchy.status();
  InlineExecutor executor;
  absl::StatusOr<RestartsResult> expected =
      RunRestarts(*hierarchy, params, {.seed = 3, .restarts = 1}, executor);
  ASSERT_TRUE(expected.ok()) << expected.status();
  const int num_levels = hierarchy->num_levels();
  ASSERT_GE(num_levels, 2);

  const std::vector<v1::PlanResponse> updates = observer.updates();
  ASSERT_EQ(updates.size(), static_cast<size_t>(num_levels));
  for (int i = 0; i < num_levels; ++i) {
    ASSERT_TRUE(updates[i].has_level_update()) << "update " << i;
    const v1::LevelUpdate& update = updates[i].level_update();
    EXPECT_EQ(update.level(), num_levels - 1 - i);  // top level first, level 0 last
    EXPECT_EQ(update.num_levels(), num_levels);
    EXPECT_EQ(Faces(update.grasp()), expected->runs[0].levels[i].grasp.faces);
  }
  const GraspReport& best = expected->best().final_grasp;
  EXPECT_EQ(result.mesh_id(), record->id);
  EXPECT_EQ(result.best().level(), 0);
  EXPECT_EQ(Faces(result.best()), best.faces);
  EXPECT_EQ(result.best().theta(), best.theta);
  EXPECT_EQ(result.best().reachable(), best.reachability <= params.reach_bound);
  EXPECT_TRUE(result.best().reachable()) << "spot, seed 3: a reachable grasp";
  EXPECT_EQ(result.warning(), AnswerWarning(*expected, params));
  EXPECT_EQ(result.level_faces_size(), num_levels);
  EXPECT_FALSE(result.hierarchy_from_cache());
  EXPECT_EQ(observer.field("hierarchy"), "built");
  EXPECT_EQ(observer.field("cache_hit"), "0");

  // The second plan takes the hierarchy from the cache; the key is noted for GetMesh.
  PlanJob again = JobOn(record, 3);
  RecordingObserver again_observer;
  absl::StatusOr<v1::PlanResponse> second = RunPlan(services(), again, stop, again_observer);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_TRUE(second->result().hierarchy_from_cache());
  EXPECT_EQ(again_observer.field("hierarchy"), "cached");
  EXPECT_EQ(Faces(second->result().best()), best.faces);
  EXPECT_EQ(keys_.Of(record->id),
            (HierarchyKeys::Keys{{params.coarsening_steps, params.top_faces}}));

  v1::GetServerStatsResponse stats;
  stats_.FillResponse(&stats);
  EXPECT_EQ(stats.plan_solve_ms().count(), 2);
}

TEST_F(PlanPipelineTest, AnInlineMeshIsStoredUnderItsSha256) {
  const std::string bytes = SpotBytes();
  PlanJob job = JobOn(nullptr, 1);
  job.inline_data = bytes;
  job.inline_format = MeshFormat::kObj;
  StopToken stop;
  RecordingObserver observer;
  absl::StatusOr<v1::PlanResponse> answer = RunPlan(services(), job, stop, observer);
  ASSERT_TRUE(answer.ok()) << answer.status();
  EXPECT_EQ(answer->result().mesh_id(), Sha256Hex(bytes));
  EXPECT_EQ(observer.mesh_id(), Sha256Hex(bytes));
  EXPECT_EQ(observer.field("load"), "built");
  EXPECT_NE(meshes_.Get(Sha256Hex(bytes)), nullptr);
}

TEST_F(PlanPipelineTest, BadInlineBytesAreTheLoadersInvalidArgument) {
  PlanJob job = JobOn(nullptr, 1);
  job.inline_data = "this is not a mesh";
  job.inline_format = MeshFormat::kObj;
  StopToken stop;
  RecordingObserver observer;
  absl::StatusOr<v1::PlanResponse> answer = RunPlan(services(), job, stop, observer);
  EXPECT_EQ(answer.status().code(), absl::StatusCode::kInvalidArgument) << answer.status();
  EXPECT_TRUE(observer.updates().empty());
}

TEST_F(PlanPipelineTest, AnUnknownMeshIsNotFoundAndSaysToUpload) {
  PlanJob job = JobOn(nullptr, 1);
  job.fetch_mesh_id = std::string(64, 'a');
  StopToken stop;
  RecordingObserver observer;
  absl::StatusOr<v1::PlanResponse> answer = RunPlan(services(), job, stop, observer);
  EXPECT_EQ(answer.status(),
            absl::NotFoundError("mesh " + std::string(64, 'a') +
                                " is not known to this server; upload it with UploadMesh first"));
}

TEST_F(PlanPipelineTest, AStoppedPlanEndsCancelledDeadlineExceededOrUnavailable) {
  std::shared_ptr<const MeshRecord> record = StoreSpot();
  ASSERT_NE(record, nullptr);
  {
    PlanJob job = JobOn(record, 1);
    StopToken stop;
    stop.RequestStop();
    RecordingObserver observer;
    EXPECT_EQ(RunPlan(services(), job, stop, observer).status(),
              absl::CancelledError("cancelled by the client"));
  }
  {
    PlanJob job = JobOn(record, 1);
    StopToken stop;
    stop.SetDeadline(std::chrono::steady_clock::now() - std::chrono::seconds(1));
    RecordingObserver observer;
    EXPECT_EQ(RunPlan(services(), job, stop, observer).status(),
              absl::DeadlineExceededError("deadline exceeded"));
  }
  {
    // A stop during the solve (here: after the first level's update) ends it too.
    class StopAtFirstUpdate final : public PlanObserver {
     public:
      explicit StopAtFirstUpdate(StopToken* stop) : stop_(stop) {}
      void OnUpdate(v1::PlanResponse) override { stop_->RequestStop(); }
      void SetMeshId(const std::string&) override {}
      void AddLogField(std::string, std::string) override {}

     private:
      StopToken* stop_;
    };
    PlanJob job = JobOn(record, 1);
    StopToken stop;
    StopAtFirstUpdate observer(&stop);
    EXPECT_EQ(RunPlan(services(), job, stop, observer).status(),
              absl::CancelledError("cancelled by the client"));
  }
  {
    // The server's shutdown cut the call off.
    drain_.StartDraining();
    drain_.CutOff();
    PlanJob job = JobOn(record, 1);
    StopToken stop;
    stop.RequestStop();
    RecordingObserver observer;
    const absl::Status status = RunPlan(services(), job, stop, observer).status();
    EXPECT_EQ(status.code(), absl::StatusCode::kUnavailable) << status;
    EXPECT_NE(status.message().find("--grace_seconds"), absl::string_view::npos) << status;
  }
}

}  // namespace
}  // namespace graspd::server
