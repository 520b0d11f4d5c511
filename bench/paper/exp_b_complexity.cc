// Sec. V-B (Fig. 6, 7): hill-climbing steps per level for every number of coarsening steps (from
// V-A's bunny runs, as in the paper) and the number of 1st-order neighbours of a face per level.
#include <algorithm>
#include <cstdio>

#include "bench/paper/experiments.h"

namespace graspd::paper {

namespace {

// Five-number summary, mean and histogram of the 1st-order neighbour counts of one level
// (|N^1(f)| - 1: f itself is not its own neighbour; faces share a vertex, SPEC.md).
Json NeighbourStats(const HierarchyLevel& level) {
  std::vector<int> counts;
  const ContactSurface& surface = level.contacts;
  for (int f = 0; f < surface.num_faces(); ++f) {
    if (!surface.usable(f)) continue;
    counts.push_back(static_cast<int>(surface.Neighbourhood(f, 1).size()) - 1);
  }
  std::sort(counts.begin(), counts.end());
  const auto at = [&](double p) {
    return counts[static_cast<size_t>(p * static_cast<double>(counts.size() - 1) + 0.5)];
  };
  double sum = 0;
  std::map<int, int> histogram;
  for (int c : counts) {
    sum += c;
    ++histogram[c];
  }
  Json hist = Json::object();
  for (const auto& [value, n] : histogram) hist[std::to_string(value)] = n;
  return {{"faces", surface.num_faces()},
          {"min", counts.front()},
          {"q1", at(0.25)},
          {"median", at(0.5)},
          {"q3", at(0.75)},
          {"max", counts.back()},
          {"mean", Round(sum / static_cast<double>(counts.size()))},
          {"histogram", hist}};
}

}  // namespace

Json RunComplexity(const HarnessConfig& config, MeshCache& cache,
                   const std::map<std::string, Json>& done) {
  const PaperObject bunny = StandIn(config, "bunny");
  Json sweep;
  if (auto it = done.find("A"); it != done.end()) {
    for (const Json& o : it->second["objects"]) {
      if (o["object"]["paper_name"] == "bunny") sweep = o;
    }
  }
  if (sweep.is_null()) sweep = LevelsSweep(config, cache, bunny);

  // Steps per level, per number of coarsening steps, indexed by level (0 = input mesh, the
  // last refined; levels - 1 = the top, where the random start is), as the paper's table.
  Json table = Json::array();
  for (const Json& setting : sweep["settings"]) {
    const int levels = setting["hierarchy"]["levels"];
    std::vector<int> max_steps(levels, 0);
    std::vector<double> sum_steps(levels, 0.0);
    int runs = 0;
    for (const Json& run : setting["runs"]) {
      ++runs;
      for (const Json& level : run["levels"]) {
        const int j = level["level"];
        const int steps = level["steps"];
        max_steps[j] = std::max(max_steps[j], steps);
        sum_steps[j] += steps;
      }
    }
    Json avg = Json::array();
    for (double s : sum_steps) avg.push_back(Round(s / std::max(runs, 1)));
    table.push_back({{"coarsening_steps", setting["coarsening_steps"]},
                     {"levels", levels},
                     {"runs", runs},
                     {"max_steps", max_steps},
                     {"avg_steps", avg}});
  }

  // Fig. 7: neighbour counts on every level of the deepest hierarchy (10 coarsening steps).
  const MeshHierarchy& deep = cache.Hierarchy(bunny.mesh, 10);
  Json neighbours = Json::array();
  for (int l = 0; l < deep.num_levels(); ++l) {
    Json stats = NeighbourStats(deep.level(l));
    stats["level"] = l;
    neighbours.push_back(stats);
  }
  std::fprintf(stderr, "  B: %zu settings, %d levels of neighbour counts\n", table.size(),
               deep.num_levels());
  return {{"experiment", "B"},
          {"figures", {"fig6", "fig7"}},
          {"object", sweep["object"]},
          {"steps_table", table},
          {"neighbour_hierarchy", HierarchyJson(deep)},
          {"neighbours", neighbours}};
}

}  // namespace graspd::paper
