// Two soft fingers (the parallel-jaw pinch) side by side with the paper's three point contacts,
// and two point contacts (never force-closed), on the same seeds, one core, hierarchy built once
// per mesh. Prints per mesh and setting the median and maximum run time, the median Q, the
// force-closed and reachable shares and the median exact evaluations. Usage:
//   soft_finger_benchmark [MESH ...] [--seeds N] [--r R] [--gamma G] [--init random|coarse]
// Defaults: the four bundled meshes, 20 seeds, r = 0.5, gamma = 0.05, random starts.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/bench_meshes.h"
#include "core/search/multilevel_solver.h"

namespace {

using graspd::bench::Median;

struct Setting {
  const char* label;
  int contacts;
  graspd::ContactModel model;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> meshes;
  int seeds = 20;
  double r = 0.5;
  double gamma = 0.05;
  graspd::InitMethod init = graspd::InitMethod::kRandom;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--r" && i + 1 < argc) {
      r = std::atof(argv[++i]);
    } else if (a == "--gamma" && i + 1 < argc) {
      gamma = std::atof(argv[++i]);
    } else if (a == "--init" && i + 1 < argc) {
      init = std::string(argv[++i]) == "coarse" ? graspd::InitMethod::kCoarseBest
                                                : graspd::InitMethod::kRandom;
    } else {
      meshes.push_back(a);
    }
  }
  if (meshes.empty()) meshes = {"stanford-bunny.obj", "fandisk.obj", "spot.obj", "homer.obj"};
  const std::vector<Setting> settings = {
      {"m=3 point", 3, graspd::ContactModel::kPoint},
      {"m=2 soft", 2, graspd::ContactModel::kSoftFinger},
      {"m=2 point", 2, graspd::ContactModel::kPoint},
  };
  std::printf(
      "r=%.3f mu=1 k=8 gamma=%.3f alpha=4 u=4 o=100 eta=1 adaptive, strict reach, %s starts; "
      "%d seeds (seed i for every row)\n",
      r, gamma, init == graspd::InitMethod::kRandom ? "random" : "coarse-best", seeds);
  std::printf("%-20s %-10s | %8s %8s | %8s | %6s %6s | %9s\n", "mesh", "setting", "med_s", "max_s",
              "med_Q", "closed", "reach", "med_evals");
  for (const std::string& name : meshes) {
    const graspd::TriangleMesh mesh = graspd::bench::LoadOrDie(name);
    auto hierarchy = graspd::MeshHierarchy::Build(mesh, {4, 100});
    if (!hierarchy.ok()) {
      std::fprintf(stderr, "%s\n", std::string(hierarchy.status().message()).c_str());
      return 1;
    }
    for (const Setting& setting : settings) {
      graspd::SolverParameters params;
      params.contacts = setting.contacts;
      params.reach_bound = r;
      params.friction.contact_model = setting.model;
      params.friction.torsional_friction = gamma;
      std::vector<double> seconds, q, evals;
      int closed = 0;
      int reachable = 0;
      const int runs = init == graspd::InitMethod::kRandom ? seeds : 1;  // coarse: deterministic
      for (int seed = 0; seed < runs; ++seed) {
        auto run = graspd::SolveMultilevel(*hierarchy, params,
                                           {.init = init, .seed = static_cast<uint64_t>(seed)});
        if (!run.ok()) {
          std::fprintf(stderr, "%s %s seed %d: %s\n", name.c_str(), setting.label, seed,
                       std::string(run.status().message()).c_str());
          return 1;
        }
        seconds.push_back(run->seconds);
        q.push_back(run->final_grasp.q);
        evals.push_back(static_cast<double>(run->counters.full_evaluations));
        closed += run->final_grasp.force_closed;
        reachable += run->final_grasp.reachable;
      }
      std::printf("%-20s %-10s | %8.4f %8.4f | %8.5f | %3d/%-2d %3d/%-2d | %9.0f\n", name.c_str(),
                  setting.label, Median(seconds), *std::max_element(seconds.begin(), seconds.end()),
                  Median(q), closed, runs, reachable, runs, Median(evals));
      std::fflush(stdout);
    }
  }
  return 0;
}
