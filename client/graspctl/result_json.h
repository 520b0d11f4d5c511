// The JSON forms graspctl prints and writes. Scripts depend on them: keep field names stable
// (README "Machine-readable output" documents every field).
#pragma once

#include <string>

#include "core/baselines/random_sampling.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/search/budget_planner.h"
#include "core/search/restarts.h"
#include "nlohmann/json.hpp"
#include "server/plan_certification.h"

namespace graspd::cli {

// What the "mesh" object of a plan describes: the same whether the hierarchy was built here or
// by a server.
struct MeshSummary {
  std::string file;
  int64_t vertices = 0;
  int64_t faces = 0;
  std::vector<int64_t> level_faces;  // level 0 first
  bool stopped_early = false;        // fewer levels than asked for
  Vec3 center = Vec3::Zero();        // the normalised frame's origin, caller's frame
  double scale = 1.0;                // the normalised frame's unit, caller's units
  double build_seconds = 0.0;
};
MeshSummary SummarizeHierarchy(const std::string& file, const MeshHierarchy& hierarchy,
                               double build_seconds);

nlohmann::json ParametersJson(const SolverParameters& params);
nlohmann::json MeshJson(const MeshSummary& mesh);
// A grasp: faces, contacts (normalised), normals, contacts_original, Q, R, theta, force_closed.
nlohmann::json GraspJson(const GraspReport& grasp);
// One level of a run: level, faces, grasp_faces, Q, R, theta, force_closed, steps, moves,
// evaluations (cumulative full Q evaluations), lut_hits, bounded, seconds (since run start),
// path (the grasp after each move on this level).
nlohmann::json LevelJson(const LevelReport& level);
nlohmann::json RunJson(const RunResult& run);
// The whole plan: mesh, parameters, levels + final of the best run, every run, best_run.
nlohmann::json PlanJson(const MeshSummary& mesh, const SolverParameters& params,
                        const RestartsResult& result, double seconds);
nlohmann::json SampleJson(const MeshSummary& mesh, const SolverParameters& params,
                          const SamplingResult& result);

// One human-readable line for a refined level (what `graspctl plan` prints as it goes).
std::string LevelLine(const LevelReport& level);
// The closing line of a plan: the best run's final grasp and the wall time.
std::string BestLine(int best_run, const GraspReport& best, double seconds);

// Budget planning: one line per new best, the budget's summary, and its JSON object
// (`budget`: seconds, evaluations asked; runs, discarded_runs, evaluations, coarse_evaluations,
// seconds spent).
std::string StartName(InitMethod start);
std::string BestUpdateLine(const BestUpdate& best);
std::string BudgetLine(const BudgetResult& result);
nlohmann::json BudgetJson(const PlanBudget& budget, const BudgetResult& result);

// Certification (plan --certify): one line per streamed bound update, the closing line
// ("optimality: gap <= 12.3 % (bound 0.0512 after 1.00 s, 4,812 nodes)" or "certified
// optimal"), and the `optimality` object (seconds_asked, nodes_asked; upper_bound, gap, exact,
// nodes, evaluations, seconds, from_certificate; grasp: the certificate's grasp, which is the
// answer, iff from_certificate).
std::string BoundUpdateLine(const server::CertifyProgress& progress);
std::string OptimalityLine(const server::PlanCertification& certification);
nlohmann::json OptimalityJson(const server::CertifyBudget& budget,
                              const server::PlanCertification& certification);

}  // namespace graspd::cli
