// proto/conversions: every conversion and its inverse agree (what the client sends the server
// reads back unchanged, and the other way), the defaults of unset fields, and the errors of
// values the enums do not have.
#include "proto/conversions/value_conversions.h"

#include "gtest/gtest.h"

namespace graspd::wire {
namespace {

TEST(ValueConversionsTest, MeshFormatsRoundTrip) {
  for (MeshFormat format : {MeshFormat::kObj, MeshFormat::kPly, MeshFormat::kStl, MeshFormat::kOff,
                            MeshFormat::kGltf, MeshFormat::kGlb}) {
    absl::StatusOr<MeshFormat> back = MeshFormatFromProto(MeshFormatToProto(format), "x.obj");
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(*back, format) << MeshFormatName(format);
  }
  EXPECT_EQ(MeshFormatToProto(MeshFormat::kAuto), v1::MESH_FORMAT_UNSPECIFIED);
  EXPECT_EQ(*MeshFormatFromProto(v1::MESH_FORMAT_UNSPECIFIED, "bunny.PLY"), MeshFormat::kPly);
  EXPECT_EQ(*MeshFormatFromProto(v1::MESH_FORMAT_UNSPECIFIED, "bunny"), MeshFormat::kAuto);
  EXPECT_EQ(MeshFormatFromProto(static_cast<v1::MeshFormat>(99), "x.obj").status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(ValueConversionsTest, SolverParametersRoundTrip) {
  SolverParameters params;
  params.contacts = 2;
  params.friction.mu = 0.4;
  params.friction.cone_edges = 12;
  params.friction.center_of_mass = Vec3(0.1, -0.2, 0.3);
  params.friction.torque_scale = 2.0;
  params.friction.contact_model = ContactModel::kSoftFinger;
  params.friction.torsional_friction = 0.2;
  params.alpha = 7.0;
  params.reach_bound = 0.133;
  params.coarsening_steps = 3;
  params.top_faces = 200;
  params.eta = 2;
  params.adaptive = false;
  params.reach_mode = ReachMode::kPaper;
  params.max_moved_contacts = 1;
  params.max_candidates_per_step = 12345;
  v1::SolverParameters proto;
  SolverParametersToProto(params, &proto);
  absl::StatusOr<SolverParameters> back = SolverParametersFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->contacts, 2);
  EXPECT_EQ(back->friction.mu, 0.4);
  EXPECT_EQ(back->friction.cone_edges, 12);
  EXPECT_EQ(back->friction.center_of_mass, Vec3(0.1, -0.2, 0.3));
  EXPECT_EQ(back->friction.torque_scale, 2.0);
  EXPECT_EQ(back->friction.contact_model, ContactModel::kSoftFinger);
  EXPECT_EQ(back->friction.torsional_friction, 0.2);
  EXPECT_EQ(back->alpha, 7.0);
  EXPECT_EQ(back->reach_bound, 0.133);
  EXPECT_EQ(back->coarsening_steps, 3);
  EXPECT_EQ(back->top_faces, 200);
  EXPECT_EQ(back->eta, 2);
  EXPECT_FALSE(back->adaptive);
  EXPECT_EQ(back->reach_mode, ReachMode::kPaper);
  EXPECT_EQ(back->max_moved_contacts, 1);
  EXPECT_EQ(back->max_candidates_per_step, 12345);
}

TEST(ValueConversionsTest, UnsetSolverParametersAreThePapersAndPointContactsSendNoGamma) {
  absl::StatusOr<SolverParameters> defaults = SolverParametersFromProto(v1::SolverParameters{});
  ASSERT_TRUE(defaults.ok()) << defaults.status();
  const SolverParameters paper;
  EXPECT_EQ(defaults->contacts, paper.contacts);
  EXPECT_EQ(defaults->reach_bound, paper.reach_bound);
  EXPECT_EQ(defaults->friction.contact_model, ContactModel::kPoint);
  v1::SolverParameters proto;
  SolverParametersToProto(paper, &proto);
  EXPECT_FALSE(proto.has_torsional_friction());
  EXPECT_EQ(proto.contact_model(), v1::CONTACT_MODEL_UNSPECIFIED);
  proto.set_eta(9);
  EXPECT_EQ(SolverParametersFromProto(proto).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ValueConversionsTest, QualityParametersRoundTrip) {
  ObjectiveParameters params;
  params.friction.mu = 0.7;
  params.friction.contact_model = ContactModel::kSoftFinger;
  params.friction.torsional_friction = 0.1;
  params.alpha = 3.0;
  params.reach_bound = 0.25;
  v1::GraspQualityParameters proto;
  QualityParametersToProto(params, &proto);
  absl::StatusOr<ObjectiveParameters> back = QualityParametersFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->friction.mu, 0.7);
  EXPECT_EQ(back->friction.contact_model, ContactModel::kSoftFinger);
  EXPECT_EQ(back->friction.torsional_friction, 0.1);
  EXPECT_EQ(back->alpha, 3.0);
  EXPECT_EQ(back->reach_bound, 0.25);
}

TEST(ValueConversionsTest, InitMethodsRoundTrip) {
  for (InitMethod method : {InitMethod::kRandom, InitMethod::kKMeans, InitMethod::kGiven,
                            InitMethod::kCoarseBest, InitMethod::kPolish}) {
    EXPECT_EQ(InitMethodFromProto(InitMethodToProto(method)), method) << InitMethodName(method);
    if (method == InitMethod::kPolish) continue;  // reported, never requested
    EXPECT_EQ(*InitMethodFromProto(InitMethodToProto(method), false), method);
  }
  EXPECT_EQ(*InitMethodFromProto(v1::INIT_METHOD_UNSPECIFIED, true), InitMethod::kGiven);
  EXPECT_EQ(*InitMethodFromProto(v1::INIT_METHOD_UNSPECIFIED, false), InitMethod::kRandom);
  EXPECT_FALSE(InitMethodFromProto(v1::INIT_METHOD_POLISH, false).ok());
  EXPECT_EQ(InitMethodFromProto(v1::INIT_METHOD_UNSPECIFIED), InitMethod::kRandom);
}

GraspReport MakeGrasp(int level) {
  GraspReport grasp;
  grasp.level = level;
  grasp.faces = {3, 1, 4};
  grasp.contacts_N = {Vec3(1, 2, 3), Vec3(4, 5, 6), Vec3(7, 8, 9)};
  grasp.contacts_O = {Vec3(-1, 2, 3), Vec3(-4, 5, 6), Vec3(-7, 8, 9)};
  grasp.normals = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  grasp.q = 0.25;
  grasp.reachability = 0.5;
  grasp.theta = 0.125;
  grasp.force_closed = true;
  grasp.reachable = true;
  return grasp;
}

void ExpectSameGrasp(const GraspReport& a, const GraspReport& b) {
  EXPECT_EQ(a.level, b.level);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.contacts_N, b.contacts_N);
  EXPECT_EQ(a.contacts_O, b.contacts_O);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.reachability, b.reachability);
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_EQ(a.force_closed, b.force_closed);
  EXPECT_EQ(a.reachable, b.reachable);
}

TEST(ValueConversionsTest, ReportsRoundTrip) {
  LevelReport level;
  level.run = 2;
  level.level = 1;
  level.num_levels = 5;
  level.level_faces = 512;
  level.grasp = MakeGrasp(1);
  level.steps = 4;
  level.moves = 3;
  level.path = {{1, 2, 3}, {1, 2, 5}};
  level.level_counters = {.full_evaluations = 10, .lut_hits = 2, .bounded = 7};
  level.counters = {.full_evaluations = 30, .lut_hits = 5, .bounded = 9};
  level.elapsed_seconds = 1.5;
  v1::LevelUpdate update;
  LevelUpdateToProto(level, &update);
  const LevelReport level_back = LevelReportFromProto(update);
  EXPECT_EQ(level_back.run, 2);
  EXPECT_EQ(level_back.level, 1);
  EXPECT_EQ(level_back.num_levels, 5);
  EXPECT_EQ(level_back.level_faces, 512);
  ExpectSameGrasp(level_back.grasp, level.grasp);
  EXPECT_EQ(level_back.steps, 4);
  EXPECT_EQ(level_back.moves, 3);
  EXPECT_EQ(level_back.path, level.path);
  EXPECT_EQ(level_back.level_counters.bounded, 7);
  EXPECT_EQ(level_back.counters.full_evaluations, 30);
  EXPECT_EQ(level_back.elapsed_seconds, 1.5);

  const BestUpdate best{.run = 6,
                        .start = InitMethod::kPolish,
                        .grasp = MakeGrasp(0),
                        .elapsed_seconds = 0.75,
                        .evaluations = 12345};
  v1::BestUpdate best_update;
  BestUpdateToProto(best, &best_update);
  const BestUpdate best_back = BestUpdateFromProto(best_update);
  EXPECT_EQ(best_back.run, 6);
  EXPECT_EQ(best_back.start, InitMethod::kPolish);
  ExpectSameGrasp(best_back.grasp, best.grasp);
  EXPECT_EQ(best_back.elapsed_seconds, 0.75);
  EXPECT_EQ(best_back.evaluations, 12345);

  RunResult run;
  run.run = 1;
  run.seed = 99;
  run.start = InitMethod::kCoarseBest;
  run.initial_top = {7, 8, 9};
  run.start_level = 2;
  run.final_grasp = MakeGrasp(0);
  run.counters = {.full_evaluations = 100, .lut_hits = 20, .bounded = 3};
  run.seconds = 2.5;
  v1::RunResult proto;
  RunResultToProto(run, &proto);
  const RunResult run_back = RunResultFromProto(proto);
  EXPECT_EQ(run_back.run, 1);
  EXPECT_EQ(run_back.seed, 99u);
  EXPECT_EQ(run_back.start, InitMethod::kCoarseBest);
  EXPECT_EQ(run_back.initial_top, run.initial_top);
  EXPECT_EQ(run_back.start_level, 2);
  ExpectSameGrasp(run_back.final_grasp, run.final_grasp);
  EXPECT_EQ(run_back.counters.lut_hits, 20);
  EXPECT_EQ(run_back.seconds, 2.5);
  EXPECT_TRUE(run_back.levels.empty());
}

}  // namespace
}  // namespace graspd::wire
