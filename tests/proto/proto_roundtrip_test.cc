// The generated graspd.v1 and grpc.health.v1 code: messages survive a wire round trip, optional
// fields keep presence, and the service descriptors have the methods and streaming flags the
// protocol promises.
#include <string>

#include "google/protobuf/descriptor.h"
#include "graspd/v1/graspd.grpc.pb.h"
#include "graspd/v1/graspd.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "gtest/gtest.h"
#include "proto/linked_descriptors.h"

namespace graspd {
namespace {

using google::protobuf::DescriptorPool;
using google::protobuf::MethodDescriptor;
using google::protobuf::ServiceDescriptor;

v1::Vec3 MakeVec3(double x, double y, double z) {
  v1::Vec3 v;
  v.set_x(x);
  v.set_y(y);
  v.set_z(z);
  return v;
}

TEST(ProtoRoundTripTest, PlanRequestKeepsEveryFieldAndPresence) {
  v1::PlanRequest request;
  request.set_mesh_id(std::string(64, 'a'));
  v1::SolverParameters* params = request.mutable_parameters();
  params->set_contacts(4);
  params->set_mu(0.5);
  params->set_adaptive(false);  // explicitly false, not "unset"
  *params->mutable_center_of_mass() = MakeVec3(0.1, -0.2, 0.3);
  request.set_init_method(v1::INIT_METHOD_GIVEN);
  request.add_initial_faces(7);
  request.add_initial_faces(11);
  request.add_initial_faces(13);
  request.add_initial_faces(17);
  request.set_restarts(2);
  request.set_seed(42);

  std::string wire;
  ASSERT_TRUE(request.SerializeToString(&wire));
  v1::PlanRequest parsed;
  ASSERT_TRUE(parsed.ParseFromString(wire));

  EXPECT_EQ(parsed.mesh_case(), v1::PlanRequest::kMeshId);
  EXPECT_EQ(parsed.mesh_id(), std::string(64, 'a'));
  const v1::SolverParameters& p = parsed.parameters();
  EXPECT_TRUE(p.has_contacts());
  EXPECT_EQ(p.contacts(), 4);
  EXPECT_DOUBLE_EQ(p.mu(), 0.5);
  ASSERT_TRUE(p.has_adaptive());
  EXPECT_FALSE(p.adaptive());
  EXPECT_DOUBLE_EQ(p.center_of_mass().z(), 0.3);
  // Unset optional fields stay unset, so the server can apply the paper's defaults.
  EXPECT_FALSE(p.has_cone_edges());
  EXPECT_FALSE(p.has_torque_scale());
  EXPECT_FALSE(p.has_alpha());
  EXPECT_FALSE(p.has_reach_bound());
  EXPECT_FALSE(p.has_coarsening_steps());
  EXPECT_FALSE(p.has_top_faces());
  EXPECT_FALSE(p.has_eta());
  EXPECT_EQ(parsed.init_method(), v1::INIT_METHOD_GIVEN);
  ASSERT_EQ(parsed.initial_faces_size(), 4);
  EXPECT_EQ(parsed.initial_faces(3), 17);
  EXPECT_EQ(parsed.restarts(), 2);
  EXPECT_EQ(parsed.seed(), 42u);
  EXPECT_EQ(parsed.SerializeAsString(), wire);
}

TEST(ProtoRoundTripTest, PlanRequestInlineMeshIsTheOtherBranchOfTheOneof) {
  v1::PlanRequest request;
  request.set_mesh_id("will be replaced");
  v1::InlineMesh* mesh = request.mutable_inline_mesh();
  mesh->set_data(std::string("solid t\nendsolid t\n"));
  mesh->set_format(v1::MESH_FORMAT_STL);

  v1::PlanRequest parsed;
  ASSERT_TRUE(parsed.ParseFromString(request.SerializeAsString()));
  EXPECT_EQ(parsed.mesh_case(), v1::PlanRequest::kInlineMesh);
  EXPECT_TRUE(parsed.mesh_id().empty());
  EXPECT_EQ(parsed.inline_mesh().format(), v1::MESH_FORMAT_STL);
  EXPECT_FALSE(parsed.has_parameters());
  EXPECT_FALSE(parsed.has_restarts());
  EXPECT_FALSE(parsed.has_seed());
}

TEST(ProtoRoundTripTest, PlanResponseWithLevelUpdate) {
  v1::PlanResponse response;
  v1::LevelUpdate* update = response.mutable_level_update();
  update->set_run(1);
  update->set_level(3);
  update->set_num_levels(5);
  update->set_level_faces(250);
  v1::Grasp* grasp = update->mutable_grasp();
  grasp->set_level(3);
  for (int i = 0; i < 3; ++i) {
    grasp->add_faces(10 * i);
    *grasp->add_contacts_normalized() = MakeVec3(i, 0.5, -0.25);
    *grasp->add_contacts_original() = MakeVec3(2.0 * i + 1, 2.0, 0.5);
    *grasp->add_normals() = MakeVec3(0, 0, 1);
  }
  grasp->set_q(0.125);
  grasp->set_reachability(0.75);
  grasp->set_theta(-1.5);
  grasp->set_force_closed(true);
  update->set_steps(6);
  update->set_moves(5);
  update->mutable_evaluations()->set_full_evaluations(1234);
  update->mutable_level_evaluations()->set_lut_hits(56);
  update->set_elapsed_seconds(0.0625);
  update->add_path()->add_faces(1);
  update->add_path()->add_faces(2);

  std::string wire;
  ASSERT_TRUE(response.SerializeToString(&wire));
  v1::PlanResponse parsed;
  ASSERT_TRUE(parsed.ParseFromString(wire));

  ASSERT_EQ(parsed.update_case(), v1::PlanResponse::kLevelUpdate);
  const v1::LevelUpdate& u = parsed.level_update();
  EXPECT_EQ(u.run(), 1);
  EXPECT_EQ(u.level(), 3);
  EXPECT_EQ(u.num_levels(), 5);
  EXPECT_EQ(u.level_faces(), 250);
  ASSERT_EQ(u.grasp().faces_size(), 3);
  EXPECT_EQ(u.grasp().faces(2), 20);
  ASSERT_EQ(u.grasp().contacts_normalized_size(), 3);
  EXPECT_DOUBLE_EQ(u.grasp().contacts_normalized(2).x(), 2.0);
  EXPECT_DOUBLE_EQ(u.grasp().contacts_original(1).x(), 3.0);
  EXPECT_DOUBLE_EQ(u.grasp().normals(0).z(), 1.0);
  EXPECT_DOUBLE_EQ(u.grasp().q(), 0.125);
  EXPECT_DOUBLE_EQ(u.grasp().reachability(), 0.75);
  EXPECT_DOUBLE_EQ(u.grasp().theta(), -1.5);
  EXPECT_TRUE(u.grasp().force_closed());
  EXPECT_EQ(u.steps(), 6);
  EXPECT_EQ(u.moves(), 5);
  EXPECT_EQ(u.evaluations().full_evaluations(), 1234);
  EXPECT_EQ(u.level_evaluations().lut_hits(), 56);
  EXPECT_DOUBLE_EQ(u.elapsed_seconds(), 0.0625);
  ASSERT_EQ(u.path_size(), 2);
  EXPECT_EQ(u.path(1).faces(0), 2);
  EXPECT_EQ(parsed.SerializeAsString(), wire);
}

TEST(ProtoRoundTripTest, UploadMeshRequestCarriesMetadataOrChunk) {
  v1::UploadMeshRequest first;
  first.mutable_metadata()->set_format(v1::MESH_FORMAT_PLY);
  first.mutable_metadata()->set_total_bytes(3);
  first.mutable_metadata()->set_file_name("bunny.ply");
  v1::UploadMeshRequest chunk;
  chunk.set_chunk(std::string("\x00\x01\x02", 3));

  v1::UploadMeshRequest parsed_first;
  v1::UploadMeshRequest parsed_chunk;
  ASSERT_TRUE(parsed_first.ParseFromString(first.SerializeAsString()));
  ASSERT_TRUE(parsed_chunk.ParseFromString(chunk.SerializeAsString()));
  ASSERT_EQ(parsed_first.payload_case(), v1::UploadMeshRequest::kMetadata);
  EXPECT_TRUE(parsed_first.metadata().has_total_bytes());
  EXPECT_EQ(parsed_first.metadata().total_bytes(), 3);
  ASSERT_EQ(parsed_chunk.payload_case(), v1::UploadMeshRequest::kChunk);
  EXPECT_EQ(parsed_chunk.chunk(), std::string("\x00\x01\x02", 3));
}

const MethodDescriptor* FindMethod(const ServiceDescriptor& service, const std::string& name) {
  const MethodDescriptor* method = service.FindMethodByName(name);
  EXPECT_NE(method, nullptr) << service.full_name() << " has no method " << name;
  return method;
}

TEST(ProtoRoundTripTest, GraspPlannerServiceHasFiveMethodsWithTheRightStreaming) {
  EXPECT_STREQ(v1::GraspPlanner::service_full_name(), "graspd.v1.GraspPlanner");
  const ServiceDescriptor* service =
      DescriptorPool::generated_pool()->FindServiceByName(v1::GraspPlanner::service_full_name());
  ASSERT_NE(service, nullptr);
  EXPECT_EQ(service->file()->name(), "graspd/v1/graspd.proto");
  EXPECT_EQ(service->file()->package(), "graspd.v1");
  ASSERT_EQ(service->method_count(), 5);

  struct Expected {
    const char* name;
    const char* input;
    const char* output;
    bool client_streaming;
    bool server_streaming;
  };
  const Expected kExpected[] = {
      {"UploadMesh", "graspd.v1.UploadMeshRequest", "graspd.v1.UploadMeshResponse", true, false},
      {"Plan", "graspd.v1.PlanRequest", "graspd.v1.PlanResponse", false, true},
      {"EvaluateGrasp", "graspd.v1.EvaluateGraspRequest", "graspd.v1.EvaluateGraspResponse", false,
       false},
      {"GetMesh", "graspd.v1.GetMeshRequest", "graspd.v1.GetMeshResponse", false, false},
      {"GetServerStats", "graspd.v1.GetServerStatsRequest", "graspd.v1.GetServerStatsResponse",
       false, false},
  };
  for (const Expected& e : kExpected) {
    SCOPED_TRACE(e.name);
    const MethodDescriptor* method = FindMethod(*service, e.name);
    ASSERT_NE(method, nullptr);
    EXPECT_EQ(method->input_type()->full_name(), e.input);
    EXPECT_EQ(method->output_type()->full_name(), e.output);
    EXPECT_EQ(method->client_streaming(), e.client_streaming);
    EXPECT_EQ(method->server_streaming(), e.server_streaming);
  }
}

TEST(ProtoRoundTripTest, HealthServiceIsDescribableForReflection) {
  EXPECT_STREQ(grpc::health::v1::Health::service_full_name(), "grpc.health.v1.Health");
  const auto files = proto::LinkedFileDescriptors();
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0]->name(), "graspd/v1/graspd.proto");
  EXPECT_EQ(files[1]->name(), "grpc/health/v1/health.proto");

  const ServiceDescriptor* health =
      DescriptorPool::generated_pool()->FindServiceByName("grpc.health.v1.Health");
  ASSERT_NE(health, nullptr);
  ASSERT_EQ(health->method_count(), 2);
  const MethodDescriptor* check = FindMethod(*health, "Check");
  const MethodDescriptor* watch = FindMethod(*health, "Watch");
  ASSERT_NE(check, nullptr);
  ASSERT_NE(watch, nullptr);
  EXPECT_FALSE(check->server_streaming());
  EXPECT_TRUE(watch->server_streaming());
  EXPECT_EQ(check->output_type()->full_name(), "grpc.health.v1.HealthCheckResponse");
}

}  // namespace
}  // namespace graspd
