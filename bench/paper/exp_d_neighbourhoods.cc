// Sec. V-D (Fig. 9): neighbourhood order eta = 1, adaptive (1, or 2 while not force-closed), 2, 3
// and 4 at the small bound r = 0.133 on the plane's stand-in: final Q and evaluations per run.
#include <cstdio>

#include "bench/paper/experiments.h"

namespace graspd::paper {

Json RunNeighbourhoods(const HarnessConfig& config, MeshCache& cache,
                       const std::map<std::string, Json>&) {
  struct Setting {
    std::string name;
    int eta;
    bool adaptive;
    // Full run: eta 2, 3 and 4 cost 2, ~35 and ~80 CPU seconds per run on the plane's stand-in,
    // so fewer runs (RESULTS.md says so).
    int starts;
    int quick_starts;
  };
  const std::vector<Setting> settings = {{"1", 1, false, 100, 3},
                                         {"adaptive", 1, true, 100, 3},
                                         {"2", 2, false, 50, 3},
                                         {"3", 3, false, 4, 1},
                                         {"4", 4, false, 2, 1}};
  const PaperObject object = StandIn(config, "plane");
  Json out = Json::array();
  for (const Setting& s : settings) {
    SolverParameters params = PaperSolverParameters();
    params.reach_bound = 0.133;
    params.eta = s.eta;
    params.adaptive = s.adaptive;
    params.coarsening_steps = 4;
    params.top_faces = config.top_faces;
    // With vertex-sharing neighbours (SPEC.md), N^4 of a face has a few hundred faces, so one
    // eta = 4 step can compare 10^7..10^8 grasps: lift the library's safety cap (not part of
    // the paper) rather than fail.
    params.max_candidates_per_step = 2'000'000'000;
    const MeshHierarchy& hierarchy = cache.Hierarchy(object.mesh, params.coarsening_steps);
    // The same top-level starts for every order (same seed: run i of every order starts from
    // the same grasp), so orders compare per start.
    const std::vector<RunResult> runs =
        RunRandomStarts(hierarchy, params, config.Starts(s.starts, s.quick_starts),
                        config.ExperimentSeed('D'), config.threads);
    out.push_back({{"setting", s.name},
                   {"params", ParamsJson(params)},
                   {"runs", RunsJson(hierarchy, params, runs)}});
    std::fprintf(stderr, "  D eta=%s: %zu runs\n", s.name.c_str(), runs.size());
  }
  const MeshHierarchy& hierarchy = cache.Hierarchy(object.mesh, 4);
  return {{"experiment", "D"},
          {"figures", {"fig9"}},
          {"object", ObjectJson(object, hierarchy)},
          {"hierarchy", HierarchyJson(hierarchy)},
          {"settings", out}};
}

}  // namespace graspd::paper
