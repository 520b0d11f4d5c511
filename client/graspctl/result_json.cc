#include "client/graspctl/result_json.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace graspd::cli {
namespace {

nlohmann::json Points(const std::vector<Vec3>& points) {
  nlohmann::json out = nlohmann::json::array();
  for (const Vec3& p : points) out.push_back({p.x(), p.y(), p.z()});
  return out;
}

}  // namespace

nlohmann::json ParametersJson(const SolverParameters& p) {
  const Vec3& z = p.friction.center_of_mass;
  const bool soft = p.friction.contact_model == ContactModel::kSoftFinger;
  nlohmann::json out = {{"contacts", p.contacts},
                        {"mu", p.friction.mu},
                        {"cone_edges", p.friction.cone_edges},
                        {"com", {z.x(), z.y(), z.z()}},
                        {"rho", p.friction.torque_scale},
                        {"r", p.reach_bound},
                        {"alpha", p.alpha},
                        {"levels", p.coarsening_steps},
                        {"top_faces", p.top_faces},
                        {"eta", p.eta},
                        {"adaptive", p.adaptive},
                        {"reach_mode", p.reach_mode == ReachMode::kPaper ? "paper" : "strict"},
                        {"max_moved_contacts", p.max_moved_contacts},
                        {"max_candidates_per_step", p.max_candidates_per_step},
                        {"contact_model", soft ? "soft_finger" : "point"}};
  if (soft) out["gamma"] = p.friction.torsional_friction;
  return out;
}

MeshSummary SummarizeHierarchy(const std::string& file, const MeshHierarchy& h,
                               double build_seconds) {
  MeshSummary mesh;
  mesh.file = file;
  mesh.vertices = h.level(0).mesh_N.num_vertices();
  mesh.faces = h.level(0).contacts.num_faces();
  for (int l = 0; l < h.num_levels(); ++l)
    mesh.level_faces.push_back(h.level(l).contacts.num_faces());
  mesh.stopped_early = h.stopped_early();
  mesh.center = h.frame().center;
  mesh.scale = h.frame().scale;
  mesh.build_seconds = build_seconds;
  return mesh;
}

nlohmann::json MeshJson(const MeshSummary& mesh) {
  const Vec3& c = mesh.center;
  return {{"file", mesh.file},
          {"vertices", mesh.vertices},
          {"faces", mesh.faces},
          {"level_faces", mesh.level_faces},
          {"stopped_early", mesh.stopped_early},
          {"normalization_center", {c.x(), c.y(), c.z()}},
          {"normalization_scale", mesh.scale},
          {"build_seconds", mesh.build_seconds}};
}

nlohmann::json GraspJson(const GraspReport& g) {
  return {{"level", g.level},
          {"faces", g.faces},
          {"contacts", Points(g.contacts_N)},
          {"normals", Points(g.normals)},
          {"contacts_original", Points(g.contacts_O)},
          {"Q", g.q},
          {"R", g.reachability},
          {"theta", g.theta},
          {"force_closed", g.force_closed},
          {"reachable", g.reachable}};
}

nlohmann::json LevelJson(const LevelReport& l) {
  return {{"level", l.level},
          {"faces", l.level_faces},
          {"grasp_faces", l.grasp.faces},
          {"contacts", Points(l.grasp.contacts_N)},
          {"normals", Points(l.grasp.normals)},
          {"contacts_original", Points(l.grasp.contacts_O)},
          {"Q", l.grasp.q},
          {"R", l.grasp.reachability},
          {"theta", l.grasp.theta},
          {"force_closed", l.grasp.force_closed},
          {"steps", l.steps},
          {"moves", l.moves},
          {"evaluations", l.counters.full_evaluations},
          {"lut_hits", l.counters.lut_hits},
          {"bounded", l.counters.bounded},
          {"seconds", l.elapsed_seconds},
          {"path", l.path}};
}

nlohmann::json RunJson(const RunResult& run) {
  nlohmann::json levels = nlohmann::json::array();
  for (const LevelReport& l : run.levels) levels.push_back(LevelJson(l));
  nlohmann::json final_grasp = GraspJson(run.final_grasp);
  final_grasp["evaluations"] = run.counters.full_evaluations;
  final_grasp["seconds"] = run.seconds;
  return {{"run", run.run},
          {"seed", run.seed},
          {"start", StartName(run.start)},
          {"initial_top_faces", run.initial_top},
          {"start_level", run.start_level},
          {"levels", levels},
          {"final", final_grasp},
          {"stopped", run.stopped},
          {"lut_hits", run.counters.lut_hits},
          {"bounded", run.counters.bounded}};
}

nlohmann::json PlanJson(const MeshSummary& mesh, const SolverParameters& params,
                        const RestartsResult& result, double seconds) {
  nlohmann::json runs = nlohmann::json::array();
  for (const RunResult& r : result.runs) runs.push_back(RunJson(r));
  const nlohmann::json& best = runs[result.best_run];
  return {{"mesh", MeshJson(mesh)},      {"parameters", ParametersJson(params)},
          {"levels", best["levels"]},    {"final", best["final"]},
          {"best_run", result.best_run}, {"runs", runs},
          {"seconds", seconds}};
}

nlohmann::json SampleJson(const MeshSummary& mesh, const SolverParameters& params,
                          const SamplingResult& result) {
  nlohmann::json final_grasp = GraspJson(result.best);
  final_grasp["evaluations"] = result.counters.full_evaluations;
  final_grasp["seconds"] = result.seconds;
  return {{"mesh", MeshJson(mesh)},    {"parameters", ParametersJson(params)},
          {"final", final_grasp},      {"reachable_samples", result.reachable_samples},
          {"draws", result.draws},     {"bounded", result.counters.bounded},
          {"stopped", result.stopped}, {"seconds", result.seconds}};
}

std::string LevelLine(const LevelReport& l) {
  return absl::StrFormat(
      "run %d level %d/%d  faces %7d  grasp [%s]  Q %.6f  R %.4f  theta %+.6f  %s  steps %d  "
      "evals %lld  %.3fs",
      l.run, l.level, l.num_levels - 1, l.level_faces, absl::StrJoin(l.grasp.faces, " "), l.grasp.q,
      l.grasp.reachability, l.grasp.theta, l.grasp.force_closed ? "force-closed" : "not-closed",
      l.steps, static_cast<long long>(l.counters.full_evaluations), l.elapsed_seconds);
}

std::string BestLine(int best_run, const GraspReport& best, double seconds) {
  return absl::StrFormat("best run %d: faces %s  Q %g  R %g  theta %g  %s  %s  (%g s)", best_run,
                         absl::StrJoin(best.faces, " "), best.q, best.reachability, best.theta,
                         best.force_closed ? "force-closed" : "NOT force-closed",
                         best.reachable ? "reachable" : "UNREACHABLE", seconds);
}

std::string StartName(InitMethod start) { return std::string(InitMethodName(start)); }

std::string BestUpdateLine(const BestUpdate& best) {
  const GraspReport& g = best.grasp;
  return absl::StrFormat(
      "best so far: run %d (%s start)  faces %s  Q %.6f  R %.4f  theta %+.6f  %s  %s  evals %lld  "
      "%.3fs",
      best.run, StartName(best.start), absl::StrJoin(g.faces, " "), g.q, g.reachability, g.theta,
      g.force_closed ? "force-closed" : "not-closed", g.reachable ? "reachable" : "unreachable",
      static_cast<long long>(best.evaluations), best.elapsed_seconds);
}

std::string BudgetLine(const BudgetResult& r) {
  return absl::StrFormat(
      "budget: %d runs counted (%d finished past the budget, not counted), %lld evaluations (%lld "
      "in the coarse search), %.3f s",
      static_cast<int>(r.runs.runs.size()), r.discarded_runs, static_cast<long long>(r.evaluations),
      static_cast<long long>(r.coarse_evaluations), r.seconds);
}

nlohmann::json BudgetJson(const PlanBudget& budget, const BudgetResult& r) {
  return {{"seconds_asked", budget.seconds},
          {"evaluations_asked", budget.evaluations},
          {"runs", r.runs.runs.size()},
          {"discarded_runs", r.discarded_runs},
          {"evaluations", r.evaluations},
          {"coarse_evaluations", r.coarse_evaluations},
          {"seconds", r.seconds}};
}

namespace {

// 4812 as "4,812": node counts run to millions.
std::string WithThousands(int64_t n) {
  std::string digits = absl::StrCat(n < 0 ? -n : n);
  std::string out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return n < 0 ? "-" + out : out;
}

}  // namespace

std::string BoundUpdateLine(const server::CertifyProgress& p) {
  return absl::StrFormat("bound: Q <= %.6f  best Q %.6f  gap %.1f %%  nodes %s  evals %lld  %.3fs",
                         p.upper_bound, p.incumbent_q, 100 * p.gap, WithThousands(p.nodes),
                         static_cast<long long>(p.evaluations), p.seconds);
}

std::string OptimalityLine(const server::PlanCertification& c) {
  const std::string after = absl::StrFormat("bound %.4g after %.2f s, %s nodes", c.upper_bound,
                                            c.seconds, WithThousands(c.nodes));
  std::string line = c.exact && c.best.reachable
                         ? absl::StrFormat("optimality: certified optimal (%s)", after)
                         : absl::StrFormat("optimality: gap <= %.1f %% (%s)", 100 * c.gap, after);
  if (c.from_certificate) {
    absl::StrAppend(&line,
                    absl::StrFormat("\nthe certificate found a better grasp: faces %s  Q %g  "
                                    "R %g  theta %g  (the answer)",
                                    absl::StrJoin(c.best.faces, " "), c.best.q, c.best.reachability,
                                    c.best.theta));
  }
  return line;
}

nlohmann::json OptimalityJson(const server::CertifyBudget& budget,
                              const server::PlanCertification& c) {
  nlohmann::json j = {{"seconds_asked", budget.seconds},
                      {"nodes_asked", budget.nodes},
                      {"upper_bound", c.upper_bound},
                      {"gap", c.gap},
                      {"exact", c.exact},
                      {"nodes", c.nodes},
                      {"evaluations", c.evaluations},
                      {"seconds", c.seconds},
                      {"from_certificate", c.from_certificate}};
  if (c.from_certificate) j["grasp"] = GraspJson(c.best);
  return j;
}

}  // namespace graspd::cli
