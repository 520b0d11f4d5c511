#include "client/graspd_client/conversions.h"

namespace graspd::client {
namespace {

void Vec3ToProto(const Vec3& v, v1::Vec3* out) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

template <typename Repeated>
std::vector<Vec3> PointsFromProto(const Repeated& points) {
  std::vector<Vec3> out;
  out.reserve(points.size());
  for (const v1::Vec3& p : points) out.emplace_back(p.x(), p.y(), p.z());
  return out;
}

EvaluationCounters CountersFromProto(const v1::Evaluations& e) {
  EvaluationCounters counters;
  counters.full_evaluations = e.full_evaluations();
  counters.lut_hits = e.lut_hits();
  counters.bounded = e.bounded();
  return counters;
}

// Point contacts leave both fields unset (what a request without them means).
template <typename Proto>
void ContactModelToProto(const FrictionModel& friction, Proto* out) {
  if (friction.contact_model != ContactModel::kSoftFinger) return;
  out->set_contact_model(v1::CONTACT_MODEL_SOFT_FINGER);
  out->set_torsional_friction(friction.torsional_friction);
}

}  // namespace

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

void QualityParametersToProto(const SolverParameters& p, v1::GraspQualityParameters* out) {
  out->set_mu(p.friction.mu);
  out->set_cone_edges(p.friction.cone_edges);
  Vec3ToProto(p.friction.center_of_mass, out->mutable_center_of_mass());
  out->set_torque_scale(p.friction.torque_scale);
  out->set_alpha(p.alpha);
  out->set_reach_bound(p.reach_bound);
  ContactModelToProto(p.friction, out);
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
  out.level_counters = CountersFromProto(u.level_evaluations());
  out.counters = CountersFromProto(u.evaluations());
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
  out.counters = CountersFromProto(r.evaluations());
  out.seconds = r.seconds();
  return out;
}

}  // namespace graspd::client
