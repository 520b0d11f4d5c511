// The coarse search alone (core/search/coarse_search.h): per mesh and bound, the level it
// chooses, how many m-tuples it lists, how many it evaluates exactly, and the median wall time
// of CoarseStarts over repetitions on one core, hierarchy built once per mesh. The best start's
// theta is printed so two builds can be checked to give the same answer. Usage:
//   coarse_search_benchmark [MESH ...] [--r 0.133,0.5] [--reps N]
// Defaults: the four bundled meshes, r = 0.133 and 0.5, 5 repetitions, m = 3, paper defaults.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "bench/bench_meshes.h"
#include "core/search/coarse_search.h"

int main(int argc, char** argv) {
  std::vector<std::string> meshes;
  std::vector<double> bounds = {0.133, 0.5};
  int reps = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--r" && i + 1 < argc) {
      bounds.clear();
      for (absl::string_view v : absl::StrSplit(argv[++i], ',')) {
        double r = 0;
        if (!absl::SimpleAtod(v, &r)) {
          std::fprintf(stderr, "--r: not a number: %s\n", std::string(v).c_str());
          return 2;
        }
        bounds.push_back(r);
      }
    } else {
      meshes.push_back(a);
    }
  }
  if (meshes.empty()) meshes = {"stanford-bunny.obj", "fandisk.obj", "spot.obj", "homer.obj"};
  std::printf("%-20s %6s | %5s %6s | %8s %8s | %9s | %10s\n", "mesh", "r", "level", "faces",
              "evals", "bounded", "median_s", "best_theta");
  for (const std::string& name : meshes) {
    const graspd::TriangleMesh mesh = graspd::bench::LoadOrDie(name);
    auto hierarchy = graspd::MeshHierarchy::Build(mesh, {4, 100});
    if (!hierarchy.ok()) {
      std::fprintf(stderr, "%s\n", std::string(hierarchy.status().message()).c_str());
      return 1;
    }
    for (double r : bounds) {
      graspd::SolverParameters params;
      params.reach_bound = r;
      std::vector<double> seconds;
      absl::StatusOr<graspd::CoarseStartsResult> result;
      for (int rep = 0; rep < reps; ++rep) {
        const auto start = std::chrono::steady_clock::now();
        result = graspd::CoarseStarts(*hierarchy, params, /*seed=*/1, graspd::kCoarseStarts);
        seconds.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        if (!result.ok()) break;
      }
      if (!result.ok()) {
        std::printf("%-20s %6.3f | %s\n", name.c_str(), r,
                    std::string(result.status().message()).c_str());
        continue;
      }
      double theta = 0;
      if (!result->grasps.empty()) {
        graspd::QualityEvaluator evaluator;
        graspd::LevelObjective objective(hierarchy->level(result->level).contacts, params,
                                         &evaluator);
        theta = objective.Evaluate(result->grasps.front()).theta;
      }
      std::printf("%-20s %6.3f | %5d %6d | %8lld %8lld | %9.4f | %10.6f\n", name.c_str(), r,
                  result->level, hierarchy->level(result->level).contacts.num_faces(),
                  static_cast<long long>(result->counters.full_evaluations),
                  static_cast<long long>(result->counters.bounded), graspd::bench::Median(seconds),
                  theta);
    }
  }
  return 0;
}
