// The EvaluateGrasp pipeline (server/evaluate_pipeline.h) without gRPC: faces and the same
// points score alike, and every bad request is InvalidArgument (or NotFound) saying why.
#include "server/evaluate_pipeline.h"

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "gtest/gtest.h"
#include "server/proto_conversions.h"
#include "tests/test_support.h"

namespace graspd::server {
namespace {

class EvaluatePipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<MeshPutResult> put = meshes_.Put(
        graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/spot.obj")),
        MeshFormat::kObj);
    ASSERT_TRUE(put.ok()) << put.status();
    record_ = put->record;
  }

  absl::Status Evaluate(const v1::EvaluateGraspRequest& request,
                        v1::EvaluateGraspResponse* response = nullptr) {
    v1::EvaluateGraspResponse ignored;
    RequestLog log;
    return EvaluateGrasp(meshes_, request, response != nullptr ? response : &ignored, &log);
  }
  v1::EvaluateGraspRequest Faces(std::initializer_list<int32_t> faces) const {
    v1::EvaluateGraspRequest request;
    request.mutable_faces()->set_mesh_id(record_->id);
    for (int32_t face : faces) request.mutable_faces()->add_faces(face);
    return request;
  }
  static v1::EvaluateGraspRequest Points(const std::vector<Vec3>& positions,
                                         const std::vector<Vec3>& normals) {
    v1::EvaluateGraspRequest request;
    for (const Vec3& p : positions) Vec3ToProto(p, request.mutable_points()->add_positions());
    for (const Vec3& n : normals) Vec3ToProto(n, request.mutable_points()->add_normals());
    return request;
  }

  MeshStore meshes_;
  std::shared_ptr<const MeshRecord> record_;
};

TEST_F(EvaluatePipelineTest, FacesAndTheSamePointsScoreAlikeAndTheLogSaysWhat) {
  const v1::EvaluateGraspRequest request = Faces({40, 2000, 4000});
  v1::EvaluateGraspResponse by_faces;
  RequestLog log;
  ASSERT_TRUE(EvaluateGrasp(meshes_, request, &by_faces, &log).ok());
  EXPECT_EQ(log.mesh_id, record_->id);
  ASSERT_EQ(log.fields.size(), 1u);
  EXPECT_EQ(log.fields[0], (std::pair<std::string, std::string>{"contacts", "faces:3"}));
  EXPECT_FALSE(log.params_digest.empty());
  const v1::Grasp& grasp = by_faces.grasp();
  EXPECT_EQ(grasp.level(), 0);
  ASSERT_EQ(grasp.faces_size(), 3);
  ASSERT_EQ(grasp.contacts_normalized_size(), 3);
  ASSERT_EQ(grasp.contacts_original_size(), 3);
  EXPECT_TRUE(std::isfinite(grasp.theta()));

  v1::EvaluateGraspRequest points;
  for (int i = 0; i < grasp.contacts_normalized_size(); ++i) {
    *points.mutable_points()->add_positions() = grasp.contacts_normalized(i);
    *points.mutable_points()->add_normals() = grasp.normals(i);
  }
  v1::EvaluateGraspResponse by_points;
  ASSERT_TRUE(Evaluate(points, &by_points).ok());
  constexpr double kTolerance = 1e-9;
  EXPECT_NEAR(by_points.grasp().q(), grasp.q(), kTolerance);
  EXPECT_NEAR(by_points.grasp().theta(), grasp.theta(), kTolerance);
  EXPECT_NEAR(by_points.grasp().reachability(), grasp.reachability(), kTolerance);
  EXPECT_EQ(by_points.grasp().force_closed(), grasp.force_closed());
}

TEST_F(EvaluatePipelineTest, BadFacesAreInvalidArgumentSayingWhy) {
  EXPECT_EQ(Evaluate(Faces({1})),
            absl::InvalidArgumentError("faces has 1 entries: give 2 to 8 faces"));
  EXPECT_EQ(Evaluate(Faces({1, 2, 1})),
            absl::InvalidArgumentError("face 1 is repeated: give distinct faces"));
  EXPECT_EQ(Evaluate(Faces({1, 5856})),
            absl::InvalidArgumentError("face 5856 does not exist: the mesh has faces 0..5855"));
  EXPECT_EQ(Evaluate(Faces({-1, 2})),
            absl::InvalidArgumentError("face -1 does not exist: the mesh has faces 0..5855"));
  v1::EvaluateGraspRequest typo = Faces({1, 2});
  typo.mutable_faces()->set_mesh_id("abc");
  EXPECT_EQ(Evaluate(typo), absl::InvalidArgumentError(
                                "faces.mesh_id must be the 64 lower-case hex digits (SHA-256) "
                                "that UploadMesh returned; got 3 characters"));
  v1::EvaluateGraspRequest unknown = Faces({1, 2});
  unknown.mutable_faces()->set_mesh_id(std::string(64, 'b'));
  EXPECT_EQ(Evaluate(unknown),
            absl::NotFoundError("mesh " + std::string(64, 'b') +
                                " is not known to this server; upload it with UploadMesh first"));
  EXPECT_EQ(
      Evaluate(v1::EvaluateGraspRequest()),
      absl::InvalidArgumentError("EvaluateGraspRequest has no contacts: set faces or points"));
}

TEST_F(EvaluatePipelineTest, BadPointsAreInvalidArgumentSayingWhy) {
  const Vec3 x(1, 0, 0);
  const Vec3 y(0, 1, 0);
  EXPECT_EQ(Evaluate(Points({x}, {x})),
            absl::InvalidArgumentError("positions has 1 entries: give 2 to 8 contacts"));
  EXPECT_EQ(Evaluate(Points({x, y}, {x})),
            absl::InvalidArgumentError(
                "normals has 1 entries but positions has 2: give one normal per contact"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Evaluate(Points({x, Vec3(nan, 0, 0)}, {x, y})),
            absl::InvalidArgumentError("contact 1 has a non-finite position or normal"));
  EXPECT_EQ(Evaluate(Points({x, y}, {x, 2 * y})),
            absl::InvalidArgumentError("normal 1 has length 2: give unit vectors (within 0.001)"));
  v1::EvaluateGraspRequest bad_friction = Points({x, -x}, {-x, x});
  bad_friction.mutable_parameters()->set_mu(-1);
  EXPECT_EQ(Evaluate(bad_friction).code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace graspd::server
