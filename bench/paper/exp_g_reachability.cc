// Sec. V-G (Fig. 12, 13): reachability bounds 0.033, 0.066, 0.2 and 0.33 on every object (share
// reachable, Q, and one example run's contact paths through the levels for the pictures), and
// 3 vs. 4 contacts at r = 0.33 on the plane's stand-in.
#include <cstdio>

#include "bench/paper/experiments.h"

namespace graspd::paper {

namespace {

constexpr double kBounds[] = {0.033, 0.066, 0.2, 0.33};

SolverParameters AdaptiveParams(const HarnessConfig& config, double r, int contacts) {
  SolverParameters params = PaperSolverParameters();
  params.reach_bound = r;
  params.contacts = contacts;
  params.eta = 1;
  params.adaptive = true;
  params.coarsening_steps = 4;
  params.top_faces = config.top_faces;
  return params;
}

// The example drawn in Fig. 12: the first run (by index, not the best) whose grasp is reachable
// and force-closed, else run 0, so the picture is typical rather than hand-picked.
size_t ExampleRun(const std::vector<RunResult>& runs, double r) {
  for (size_t i = 0; i < runs.size(); ++i) {
    const GraspReport& g = runs[i].final_grasp;
    if (g.force_closed && g.reachability <= r) return i;
  }
  return 0;
}

}  // namespace

Json RunReachability(const HarnessConfig& config, MeshCache& cache,
                     const std::map<std::string, Json>&) {
  const uint64_t seed = config.ExperimentSeed('G');
  Json objects = Json::array();
  for (const PaperObject& object : PaperObjects(config)) {
    const MeshHierarchy& hierarchy = cache.Hierarchy(object.mesh, 4);
    Json bounds = Json::array();
    for (double r : kBounds) {
      const SolverParameters params = AdaptiveParams(config, r, 3);
      const std::vector<RunResult> runs =
          RunRandomStarts(hierarchy, params, config.Starts(50, 3), seed, config.threads);
      const size_t example = ExampleRun(runs, r);
      Json paths = ContactPathsJson(hierarchy, runs[example]);
      paths["run"] = example;
      bounds.push_back({{"r", r},
                        {"params", ParamsJson(params)},
                        {"runs", RunsJson(hierarchy, params, runs)},
                        {"example", paths}});
      std::fprintf(stderr, "  G %s r=%.3f: %zu runs\n", object.paper_name.c_str(), r, runs.size());
    }
    objects.push_back({{"object", ObjectJson(object, hierarchy)},
                       {"hierarchy", HierarchyJson(hierarchy)},
                       {"display_mesh", DisplayMeshJson(hierarchy, config.quick ? 500 : 2000)},
                       {"bounds", bounds}});
  }

  // Fig. 13: 3 and 4 contacts (40 runs each: a 4-contact run costs seconds, its neighbourhood
  // products have |N|^4 grasps).
  const PaperObject plane = StandIn(config, "plane");
  const MeshHierarchy& hierarchy = cache.Hierarchy(plane.mesh, 4);
  Json contacts = Json::array();
  for (int m : {3, 4}) {
    const SolverParameters params = AdaptiveParams(config, 0.33, m);
    const std::vector<RunResult> runs =
        RunRandomStarts(hierarchy, params, config.Starts(40, 2), seed + 13, config.threads);
    contacts.push_back({{"contacts", m},
                        {"params", ParamsJson(params)},
                        {"runs", RunsJson(hierarchy, params, runs)}});
    std::fprintf(stderr, "  G plane m=%d: %zu runs\n", m, runs.size());
  }
  return {{"experiment", "G"},
          {"figures", {"fig12", "fig13"}},
          {"bounds", kBounds},
          {"objects", objects},
          {"contacts_object", ObjectJson(plane, hierarchy)},
          {"contacts", contacts}};
}

}  // namespace graspd::paper
