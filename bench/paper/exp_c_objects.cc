// Sec. V-C (Fig. 8): Q across objects of different complexity; V-A's setup with r = 1.0 and
// 4 coarsening steps.
#include <cstdio>

#include "bench/paper/experiments.h"

namespace graspd::paper {

Json RunObjects(const HarnessConfig& config, MeshCache& cache, const std::map<std::string, Json>&) {
  SolverParameters params = PaperSolverParameters();
  params.reach_bound = 1.0;
  params.eta = 1;
  params.adaptive = false;
  params.coarsening_steps = 4;
  params.top_faces = config.top_faces;
  Json objects = Json::array();
  for (const PaperObject& object : PaperObjects(config)) {
    const MeshHierarchy& hierarchy = cache.Hierarchy(object.mesh, params.coarsening_steps);
    const std::vector<RunResult> runs = RunRandomStarts(hierarchy, params, config.Starts(100, 6),
                                                        config.ExperimentSeed('C'), config.threads);
    objects.push_back({{"object", ObjectJson(object, hierarchy)},
                       {"hierarchy", HierarchyJson(hierarchy)},
                       {"runs", RunsJson(hierarchy, params, runs)}});
    std::fprintf(stderr, "  C %s: %zu runs\n", object.paper_name.c_str(), runs.size());
  }
  return {{"experiment", "C"},
          {"figures", {"fig8"}},
          {"params", ParamsJson(params)},
          {"objects", objects}};
}

}  // namespace graspd::paper
