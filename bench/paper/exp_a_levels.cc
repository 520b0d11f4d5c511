// Sec. V-A (Fig. 4, 5): how the number of coarsening steps changes the share of reachable grasps
// and the quality of the reachable ones. r = 0.5, eta = 1 (no adaptive step), random starts.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "bench/paper/experiments.h"
#include "core/quality/grasp_quality.h"
#include "core/search/level_objective.h"

namespace graspd::paper {

namespace {

constexpr int kCoarseningSteps[] = {0, 1, 2, 3, 4, 6, 8, 10};

}  // namespace

Json LevelsSweep(const HarnessConfig& config, MeshCache& cache, const PaperObject& object) {
  Json settings = Json::array();
  for (int u : kCoarseningSteps) {
    SolverParameters params = PaperSolverParameters();
    params.reach_bound = 0.5;
    params.eta = 1;
    params.adaptive = false;  // "only the 1st-order neighborhood is considered"
    params.coarsening_steps = u;
    params.top_faces = config.top_faces;
    const MeshHierarchy& hierarchy = cache.Hierarchy(object.mesh, u);
    const std::vector<RunResult> runs =
        RunRandomStarts(hierarchy, params, config.Starts(100, 6),
                        config.ExperimentSeed('A') + static_cast<uint64_t>(u), config.threads);
    settings.push_back({{"coarsening_steps", u},
                        {"hierarchy", HierarchyJson(hierarchy)},
                        {"params", ParamsJson(params)},
                        {"runs", RunsJson(hierarchy, params, runs)}});
    std::fprintf(stderr, "  A %s u=%d: %zu runs\n", object.paper_name.c_str(), u, runs.size());
  }
  return {{"object", ObjectJson(object, cache.Hierarchy(object.mesh, 0))}, {"settings", settings}};
}

Json RunLevels(const HarnessConfig& config, MeshCache& cache, const std::map<std::string, Json>&) {
  Json objects = Json::array();
  for (const PaperObject& object : PaperObjects(config)) {
    objects.push_back(LevelsSweep(config, cache, object));
  }
  return {{"experiment", "A"},
          {"figures", {"fig4", "fig5"}},
          {"coarsening_steps", kCoarseningSteps},
          {"objects", objects}};
}

}  // namespace graspd::paper

namespace graspd::paper {

namespace {

// One variant of A's setting for the Fig. 4 diagnosis.
struct ReachVariant {
  std::string label;
  int coarsening_steps = 1;
  int64_t top_faces = 0;  // 0: the configuration's; -1: level 1 of the u = 2 hierarchy
  ReachMode mode = ReachMode::kPaper;
  double alpha = 4.0;
};

double MedianOf(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

}  // namespace

Json DiagnoseReach(const HarnessConfig& config, MeshCache& cache) {
  const std::vector<ReachVariant> variants = {
      {"paper, u = 1", 1, 0, ReachMode::kPaper, 4.0},
      {"paper, u = 2", 2, 0, ReachMode::kPaper, 4.0},
      {"paper, u = 1, top = u=2's level 1", 1, -1, ReachMode::kPaper, 4.0},
      {"paper, u = 1, alpha = 100", 1, 0, ReachMode::kPaper, 100.0},
      {"strict, u = 1", 1, 0, ReachMode::kStrict, 4.0},
  };
  const double r = 0.5;
  Json objects = Json::array();
  std::printf(
      "Fig. 4 diagnosis: r = %.1f, eta = 1, %d random starts per row (A's seeds)\n"
      "%-8s | %-34s | %6s | %6s | %6s | %6s | %6s | %7s | %7s | %6s | %6s | %6s | %6s\n",
      r, config.Starts(100, 6), "object", "variant", "top", "reach", "R<1.01r", "top ok", "ext ok",
      "med R>r", "max R", "R>r ds", "shift", "L0 mv", "med Q");
  for (const PaperObject& object : PaperObjects(config)) {
    Json rows = Json::array();
    for (const ReachVariant& v : variants) {
      int64_t top_faces = v.top_faces;
      if (top_faces < 0) top_faces = cache.Hierarchy(object.mesh, 2).level(1).contacts.num_faces();
      const MeshHierarchy& hierarchy = cache.Hierarchy(object.mesh, v.coarsening_steps, top_faces);
      SolverParameters params = PaperSolverParameters();
      params.reach_bound = r;
      params.eta = 1;
      params.adaptive = false;
      params.coarsening_steps = v.coarsening_steps;
      params.top_faces = top_faces > 0 ? top_faces : config.top_faces;
      params.reach_mode = v.mode;
      params.alpha = v.alpha;
      const std::vector<RunResult> runs = RunRandomStarts(
          hierarchy, params, config.Starts(100, 6),
          config.ExperimentSeed('A') + static_cast<uint64_t>(v.coarsening_steps), config.threads);
      int reachable = 0, near = 0, top_ok = 0, ext_ok = 0;
      std::vector<double> beyond, q, moves, shift;
      std::set<GraspFaces> unreachable_grasps;
      double max_r = 0;
      QualityEvaluator evaluator;
      LevelObjective level0(hierarchy.level(0).contacts, params, &evaluator);
      Json per_run = Json::array();
      for (const RunResult& run : runs) {
        const GraspReport& g = run.final_grasp;
        const LevelReport& top = run.levels.front();
        const LevelReport& last = run.levels.back();
        // R of the grasp the top level's climb ended on (on the top level) and of that grasp's
        // descent onto level 0 (the start of level 0's climb).
        const double r_top = top.grasp.reachability;
        const double r_ext = level0.Evaluate(last.path.front()).reachability;
        reachable += g.reachability <= r;
        near += g.reachability <= 1.01 * r;
        top_ok += r_top <= r;
        ext_ok += r_ext <= r;
        if (g.reachability > r) {
          beyond.push_back(g.reachability);
          GraspFaces faces = g.faces;
          std::sort(faces.begin(), faces.end());
          unreachable_grasps.insert(faces);
        }
        // How far Eq. 5 moved each contact: top-level midpoint to its level-0 match.
        double run_shift = 0;
        for (size_t i = 0; i < last.path.front().size(); ++i) {
          run_shift = std::max(
              run_shift,
              (top.grasp.contacts_N[i] - hierarchy.level(0).contacts.midpoint(last.path.front()[i]))
                  .norm());
        }
        shift.push_back(run_shift);
        if (g.reachability <= r) q.push_back(g.q);
        max_r = std::max(max_r, g.reachability);
        moves.push_back(last.moves);
        per_run.push_back({{"r_top", Round(r_top)},
                           {"r_extended", Round(r_ext)},
                           {"r_final", Round(g.reachability)},
                           {"q", Round(g.q)},
                           {"extension_shift", Round(run_shift)},
                           {"level0_moves", last.moves}});
      }
      const double n = static_cast<double>(runs.size());
      std::printf(
          "%-8s | %-34s | %6d | %5.0f%% | %5.0f%% | %5.0f%% | %5.0f%% | %7.3f | %7.3f | "
          "%6zu | %6.3f | %6.0f | %6.4f\n",
          object.paper_name.c_str(), v.label.c_str(),
          hierarchy.level(hierarchy.num_levels() - 1).contacts.num_faces(), 100 * reachable / n,
          100 * near / n, 100 * top_ok / n, 100 * ext_ok / n, MedianOf(beyond), max_r,
          unreachable_grasps.size(), MedianOf(shift), MedianOf(moves), MedianOf(q));
      std::fflush(stdout);
      rows.push_back({{"variant", v.label},
                      {"hierarchy", HierarchyJson(hierarchy)},
                      {"params", ParamsJson(params)},
                      {"runs", per_run}});
    }
    objects.push_back({{"object", object.paper_name}, {"mesh", object.mesh}, {"variants", rows}});
  }
  return {{"diagnosis", "fig4"}, {"r", r}, {"objects", objects}};
}

}  // namespace graspd::paper
