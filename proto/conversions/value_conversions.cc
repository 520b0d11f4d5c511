#include "proto/conversions/value_conversions.h"

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace graspd::wire {
namespace {

template <typename Repeated>
std::vector<Vec3> PointsFromProto(const Repeated& points) {
  std::vector<Vec3> out;
  out.reserve(points.size());
  for (const v1::Vec3& p : points) out.emplace_back(p.x(), p.y(), p.z());
  return out;
}

// Point contacts leave both fields unset (what a request without them means).
template <typename Proto>
void ContactModelToProto(const FrictionModel& friction, Proto* out) {
  if (friction.contact_model != ContactModel::kSoftFinger) return;
  out->set_contact_model(v1::CONTACT_MODEL_SOFT_FINGER);
  out->set_torsional_friction(friction.torsional_friction);
}

// The contact-model fields, which SolverParameters and GraspQualityParameters share.
template <typename Proto>
absl::Status ContactModelFromProto(const Proto& proto, FrictionModel* friction) {
  switch (proto.contact_model()) {
    case v1::CONTACT_MODEL_UNSPECIFIED:
    case v1::CONTACT_MODEL_POINT:
      friction->contact_model = ContactModel::kPoint;
      break;
    case v1::CONTACT_MODEL_SOFT_FINGER:
      friction->contact_model = ContactModel::kSoftFinger;
      break;
    default:
      return absl::InvalidArgumentError(absl::StrCat(
          "contact_model = ", static_cast<int>(proto.contact_model()),
          " is not a ContactModel: give CONTACT_MODEL_POINT (1), CONTACT_MODEL_SOFT_FINGER (2) "
          "or leave it unset"));
  }
  if (proto.has_torsional_friction()) {
    if (friction->contact_model != ContactModel::kSoftFinger) {
      return absl::InvalidArgumentError(
          "torsional_friction (gamma) is a parameter of soft fingers: set contact_model = "
          "CONTACT_MODEL_SOFT_FINGER too, or leave torsional_friction unset");
    }
    friction->torsional_friction = proto.torsional_friction();
  }
  return absl::OkStatus();
}

}  // namespace

void Vec3ToProto(const Vec3& v, v1::Vec3* out) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

Vec3 Vec3FromProto(const v1::Vec3& v) { return Vec3(v.x(), v.y(), v.z()); }

v1::MeshFormat MeshFormatToProto(MeshFormat format) {
  switch (format) {
    case MeshFormat::kObj:
      return v1::MESH_FORMAT_OBJ;
    case MeshFormat::kPly:
      return v1::MESH_FORMAT_PLY;
    case MeshFormat::kStl:
      return v1::MESH_FORMAT_STL;
    case MeshFormat::kOff:
      return v1::MESH_FORMAT_OFF;
    case MeshFormat::kGltf:
      return v1::MESH_FORMAT_GLTF;
    case MeshFormat::kGlb:
      return v1::MESH_FORMAT_GLB;
    case MeshFormat::kAuto:
      break;
  }
  return v1::MESH_FORMAT_UNSPECIFIED;
}

absl::StatusOr<MeshFormat> MeshFormatFromProto(v1::MeshFormat format,
                                               const std::string& file_name) {
  switch (format) {
    case v1::MESH_FORMAT_UNSPECIFIED:
      return MeshFormatFromFileName(file_name);
    case v1::MESH_FORMAT_OBJ:
      return MeshFormat::kObj;
    case v1::MESH_FORMAT_PLY:
      return MeshFormat::kPly;
    case v1::MESH_FORMAT_STL:
      return MeshFormat::kStl;
    case v1::MESH_FORMAT_OFF:
      return MeshFormat::kOff;
    case v1::MESH_FORMAT_GLTF:
      return MeshFormat::kGltf;
    case v1::MESH_FORMAT_GLB:
      return MeshFormat::kGlb;
    default:
      return absl::InvalidArgumentError(absl::StrCat(
          "format = ", static_cast<int>(format),
          " is not a MeshFormat: give MESH_FORMAT_OBJ (1), PLY (2), STL (3), OFF (4), GLTF (5), "
          "GLB (6) or leave it unset (guessed from file_name, else detected from the bytes)"));
  }
}

void SolverParametersToProto(const SolverParameters& p, v1::SolverParameters* out) {
  out->set_contacts(p.contacts);
  out->set_mu(p.friction.mu);
  out->set_cone_edges(p.friction.cone_edges);
  Vec3ToProto(p.friction.center_of_mass, out->mutable_center_of_mass());
  out->set_torque_scale(p.friction.torque_scale);
  out->set_alpha(p.alpha);
  out->set_reach_bound(p.reach_bound);
  out->set_coarsening_steps(p.coarsening_steps);
  out->set_top_faces(static_cast<int32_t>(p.top_faces));
  out->set_eta(p.eta);
  out->set_adaptive(p.adaptive);
  out->set_reach_mode(p.reach_mode == ReachMode::kPaper ? v1::REACH_MODE_PAPER
                                                        : v1::REACH_MODE_STRICT);
  out->set_max_moved_contacts(p.max_moved_contacts);
  out->set_max_candidates_per_step(p.max_candidates_per_step);
  ContactModelToProto(p.friction, out);
}

absl::StatusOr<SolverParameters> SolverParametersFromProto(const v1::SolverParameters& proto) {
  SolverParameters p;
  if (proto.has_contacts()) p.contacts = proto.contacts();
  if (proto.has_mu()) p.friction.mu = proto.mu();
  if (proto.has_cone_edges()) p.friction.cone_edges = proto.cone_edges();
  if (proto.has_center_of_mass()) p.friction.center_of_mass = Vec3FromProto(proto.center_of_mass());
  if (proto.has_torque_scale()) p.friction.torque_scale = proto.torque_scale();
  if (proto.has_alpha()) p.alpha = proto.alpha();
  if (proto.has_reach_bound()) p.reach_bound = proto.reach_bound();
  if (proto.has_coarsening_steps()) p.coarsening_steps = proto.coarsening_steps();
  if (proto.has_top_faces()) p.top_faces = proto.top_faces();
  if (proto.has_eta()) p.eta = proto.eta();
  if (proto.has_adaptive()) p.adaptive = proto.adaptive();
  switch (proto.reach_mode()) {
    case v1::REACH_MODE_UNSPECIFIED:
    case v1::REACH_MODE_STRICT:
      p.reach_mode = ReachMode::kStrict;
      break;
    case v1::REACH_MODE_PAPER:
      p.reach_mode = ReachMode::kPaper;
      break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("reach_mode = ", static_cast<int>(proto.reach_mode()),
                       " is not a ReachMode: give REACH_MODE_STRICT (1), REACH_MODE_PAPER (2) or "
                       "leave it unset"));
  }
  if (proto.has_max_moved_contacts()) p.max_moved_contacts = proto.max_moved_contacts();
  if (proto.has_max_candidates_per_step()) {
    p.max_candidates_per_step = proto.max_candidates_per_step();
  }
  if (absl::Status s = ContactModelFromProto(proto, &p.friction); !s.ok()) return s;
  const absl::Status status = ValidateSolverParameters(p);
  if (!status.ok()) return status;
  return p;
}

void QualityParametersToProto(const ObjectiveParameters& p, v1::GraspQualityParameters* out) {
  out->set_mu(p.friction.mu);
  out->set_cone_edges(p.friction.cone_edges);
  Vec3ToProto(p.friction.center_of_mass, out->mutable_center_of_mass());
  out->set_torque_scale(p.friction.torque_scale);
  out->set_alpha(p.alpha);
  out->set_reach_bound(p.reach_bound);
  ContactModelToProto(p.friction, out);
}

void QualityParametersToProto(const SolverParameters& p, v1::GraspQualityParameters* out) {
  QualityParametersToProto(p.objective(), out);
}

absl::StatusOr<ObjectiveParameters> QualityParametersFromProto(
    const v1::GraspQualityParameters& proto) {
  ObjectiveParameters p;
  if (proto.has_mu()) p.friction.mu = proto.mu();
  if (proto.has_cone_edges()) p.friction.cone_edges = proto.cone_edges();
  if (proto.has_center_of_mass()) p.friction.center_of_mass = Vec3FromProto(proto.center_of_mass());
  if (proto.has_torque_scale()) p.friction.torque_scale = proto.torque_scale();
  if (proto.has_alpha()) p.alpha = proto.alpha();
  if (proto.has_reach_bound()) p.reach_bound = proto.reach_bound();
  if (absl::Status s = ContactModelFromProto(proto, &p.friction); !s.ok()) return s;
  if (absl::Status s = ValidateObjectiveParameters(p); !s.ok()) return s;
  return p;
}

v1::InitMethod InitMethodToProto(InitMethod method) {
  switch (method) {
    case InitMethod::kRandom:
      return v1::INIT_METHOD_RANDOM;
    case InitMethod::kKMeans:
      return v1::INIT_METHOD_KMEANS;
    case InitMethod::kGiven:
      return v1::INIT_METHOD_GIVEN;
    case InitMethod::kCoarseBest:
      return v1::INIT_METHOD_COARSE_BEST;
    case InitMethod::kPolish:
      return v1::INIT_METHOD_POLISH;
  }
  return v1::INIT_METHOD_UNSPECIFIED;
}

absl::StatusOr<InitMethod> InitMethodFromProto(v1::InitMethod method, bool has_initial_faces) {
  switch (method) {
    case v1::INIT_METHOD_UNSPECIFIED:
      return has_initial_faces ? InitMethod::kGiven : InitMethod::kRandom;
    case v1::INIT_METHOD_RANDOM:
      return InitMethod::kRandom;
    case v1::INIT_METHOD_KMEANS:
      return InitMethod::kKMeans;
    case v1::INIT_METHOD_GIVEN:
      return InitMethod::kGiven;
    case v1::INIT_METHOD_COARSE_BEST:
      return InitMethod::kCoarseBest;
    case v1::INIT_METHOD_POLISH:
      return absl::InvalidArgumentError(
          "init_method POLISH only reports a budget's refinement: give RANDOM, KMEANS, GIVEN, "
          "COARSE_BEST or leave it unset");
    default:
      return absl::InvalidArgumentError(absl::StrCat(
          "init_method = ", static_cast<int>(method),
          " is not an InitMethod: give RANDOM (1), KMEANS (2), GIVEN (3), COARSE_BEST (4) or "
          "leave it unset"));
  }
}

InitMethod InitMethodFromProto(v1::InitMethod method) {
  switch (method) {
    case v1::INIT_METHOD_KMEANS:
      return InitMethod::kKMeans;
    case v1::INIT_METHOD_GIVEN:
      return InitMethod::kGiven;
    case v1::INIT_METHOD_COARSE_BEST:
      return InitMethod::kCoarseBest;
    case v1::INIT_METHOD_POLISH:
      return InitMethod::kPolish;
    default:
      return InitMethod::kRandom;
  }
}

void EvaluationsToProto(const EvaluationCounters& counters, v1::Evaluations* out) {
  out->set_full_evaluations(counters.full_evaluations);
  out->set_lut_hits(counters.lut_hits);
  out->set_bounded(counters.bounded);
}

void GraspToProto(const GraspReport& grasp, v1::Grasp* out) {
  out->set_level(grasp.level);
  for (int32_t face : grasp.faces) out->add_faces(face);
  for (const Vec3& p_N : grasp.contacts_N) Vec3ToProto(p_N, out->add_contacts_normalized());
  for (const Vec3& p_O : grasp.contacts_O) Vec3ToProto(p_O, out->add_contacts_original());
  for (const Vec3& n : grasp.normals) Vec3ToProto(n, out->add_normals());
  out->set_q(grasp.q);
  out->set_reachability(grasp.reachability);
  out->set_theta(grasp.theta);
  out->set_force_closed(grasp.force_closed);
  out->set_reachable(grasp.reachable);
}

void LevelUpdateToProto(const LevelReport& report, v1::LevelUpdate* out) {
  out->set_run(report.run);
  out->set_level(report.level);
  out->set_num_levels(report.num_levels);
  out->set_level_faces(report.level_faces);
  GraspToProto(report.grasp, out->mutable_grasp());
  out->set_steps(report.steps);
  out->set_moves(report.moves);
  EvaluationsToProto(report.level_counters, out->mutable_level_evaluations());
  EvaluationsToProto(report.counters, out->mutable_evaluations());
  out->set_elapsed_seconds(report.elapsed_seconds);
  for (const GraspFaces& faces : report.path) {
    v1::GraspFaces* step = out->add_path();
    for (int32_t face : faces) step->add_faces(face);
  }
}

void RunResultToProto(const RunResult& run, v1::RunResult* out) {
  out->set_run(run.run);
  out->set_seed(run.seed);
  for (int32_t face : run.initial_top) out->mutable_initial_top()->add_faces(face);
  GraspToProto(run.final_grasp, out->mutable_final_grasp());
  EvaluationsToProto(run.counters, out->mutable_evaluations());
  out->set_seconds(run.seconds);
  out->set_start(InitMethodToProto(run.start));
  out->set_start_level(run.start_level);
}

EvaluationCounters EvaluationsFromProto(const v1::Evaluations& e) {
  EvaluationCounters counters;
  counters.full_evaluations = e.full_evaluations();
  counters.lut_hits = e.lut_hits();
  counters.bounded = e.bounded();
  return counters;
}

void BestUpdateToProto(const BestUpdate& best, v1::BestUpdate* out) {
  out->set_run(best.run);
  out->set_start(InitMethodToProto(best.start));
  GraspToProto(best.grasp, out->mutable_grasp());
  out->set_elapsed_seconds(best.elapsed_seconds);
  out->set_evaluations(best.evaluations);
}

BestUpdate BestUpdateFromProto(const v1::BestUpdate& update) {
  return {.run = update.run(),
          .start = InitMethodFromProto(update.start()),
          .grasp = GraspReportFromProto(update.grasp()),
          .elapsed_seconds = update.elapsed_seconds(),
          .evaluations = update.evaluations()};
}

GraspReport GraspReportFromProto(const v1::Grasp& g) {
  GraspReport out;
  out.level = g.level();
  out.faces.assign(g.faces().begin(), g.faces().end());
  out.contacts_N = PointsFromProto(g.contacts_normalized());
  out.contacts_O = PointsFromProto(g.contacts_original());
  out.normals = PointsFromProto(g.normals());
  out.q = g.q();
  out.reachability = g.reachability();
  out.theta = g.theta();
  out.force_closed = g.force_closed();
  out.reachable = g.reachable();
  return out;
}

LevelReport LevelReportFromProto(const v1::LevelUpdate& u) {
  LevelReport out;
  out.run = u.run();
  out.level = u.level();
  out.num_levels = u.num_levels();
  out.level_faces = u.level_faces();
  out.grasp = GraspReportFromProto(u.grasp());
  out.steps = u.steps();
  out.moves = u.moves();
  for (const v1::GraspFaces& step : u.path())
    out.path.emplace_back(step.faces().begin(), step.faces().end());
  out.level_counters = EvaluationsFromProto(u.level_evaluations());
  out.counters = EvaluationsFromProto(u.evaluations());
  out.elapsed_seconds = u.elapsed_seconds();
  return out;
}

RunResult RunResultFromProto(const v1::RunResult& r) {
  RunResult out;
  out.run = r.run();
  out.seed = r.seed();
  out.initial_top.assign(r.initial_top().faces().begin(), r.initial_top().faces().end());
  out.start_level = r.start_level();
  out.final_grasp = GraspReportFromProto(r.final_grasp());
  out.start = InitMethodFromProto(r.start());
  out.counters = EvaluationsFromProto(r.evaluations());
  out.seconds = r.seconds();
  return out;
}

}  // namespace graspd::wire
