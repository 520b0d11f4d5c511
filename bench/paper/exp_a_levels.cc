// Sec. V-A (Fig. 4, 5): how the number of coarsening steps changes the share of reachable grasps
// and the quality of the reachable ones. r = 0.5, eta = 1 (no adaptive step), random starts.
#include <cstdio>

#include "bench/paper/experiments.h"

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
