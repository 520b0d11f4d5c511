// Sec. V-F (Fig. 11): the k-means heuristic's 20 starts on the top level, each refined by ours and,
// separately, closed onto the input mesh by fingertip closing; r = 0.33, every object.
#include <cstdio>

#include "bench/paper/experiments.h"
#include "core/baselines/fingertip_closing.h"
#include "core/quality/grasp_quality.h"
#include "core/search/initialization.h"
#include "core/search/level_objective.h"

namespace graspd::paper {

Json RunHeuristic(const HarnessConfig& config, MeshCache& cache,
                  const std::map<std::string, Json>&) {
  SolverParameters params = PaperSolverParameters();
  params.reach_bound = 0.33;
  params.eta = 1;
  params.adaptive = true;
  params.coarsening_steps = 4;
  params.top_faces = config.top_faces;
  const uint64_t seed = config.ExperimentSeed('F');
  Json objects = Json::array();
  for (const PaperObject& object : PaperObjects(config)) {
    const MeshHierarchy& hierarchy = cache.Hierarchy(object.mesh, params.coarsening_steps);
    const int top = hierarchy.num_levels() - 1;
    QualityEvaluator evaluator;
    LevelObjective objective(hierarchy.level(top).contacts, params, &evaluator);
    const std::vector<GraspFaces> starts =
        OrDie(KMeansStarts(hierarchy.level(top), objective, seed), "k-means starts");
    Json pairs = Json::array();
    for (size_t i = 0; i < starts.size(); ++i) {
      SolveOptions options;
      options.init = InitMethod::kKMeans;
      options.seed = seed;
      options.run = static_cast<int>(i);
      const RunResult ours = OrDie(SolveMultilevelFrom(hierarchy, params, starts[i], options),
                                   "refining a k-means start");
      const FingertipResult closed =
          OrDie(CloseFingertips(hierarchy, params, top, starts[i]), "fingertip closing");
      const GraspReport& g = closed.grasp;
      pairs.push_back({{"start", starts[i]},
                       {"start_theta", Round(objective.Evaluate(starts[i]).theta)},
                       {"ours", RunJson(hierarchy, params, ours)},
                       {"fingertip",
                        {{"q", Round(g.q)},
                         {"reachability", Round(g.reachability)},
                         {"theta", Round(g.theta)},
                         {"reachable", g.reachability <= params.reach_bound},
                         {"force_closed", g.force_closed},
                         {"missed_contacts", closed.missed_contacts}}}});
    }
    objects.push_back({{"object", ObjectJson(object, hierarchy)},
                       {"hierarchy", HierarchyJson(hierarchy)},
                       {"starts", pairs}});
    std::fprintf(stderr, "  F %s: %zu starts\n", object.paper_name.c_str(), starts.size());
  }
  return {{"experiment", "F"},
          {"figures", {"fig11"}},
          {"params", ParamsJson(params)},
          {"objects", objects}};
}

}  // namespace graspd::paper
