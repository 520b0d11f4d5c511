// Solver vs. the random-sampling baseline on one mesh, side by side in one process, one core.
// Prints per-seed rows and medians. Usage:
//   solver_benchmark [MESH] [--subdiv K] [--seeds N] [--samples N] [--r R]
//                    [--simplifier edge|cgal|meshopt]
// MESH is a bundled mesh name (default stanford-bunny.obj) or a path; --subdiv K splits every
// face into 4, K times (the scaling study); --samples 0 skips the sampling baseline.
// --simplifier picks the hierarchy's level simplifier (default edge, as in production; cgal the
// one used before; meshopt meshoptimizer's, bench only).
// Defaults: 20 seeds, 50,000 reachable samples, r = 0.133 (paper Sec. V-E).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/bench_meshes.h"
#include "bench/meshopt_simplification.h"
#include "core/baselines/random_sampling.h"
#include "core/search/multilevel_solver.h"

namespace {

using graspd::bench::Median;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

int main(int argc, char** argv) {
  std::string mesh_path = "stanford-bunny.obj";
  int subdiv = 0;
  int seeds = 20;
  int64_t samples = 50'000;
  double r = 0.133;
  graspd::HierarchyOptions hierarchy_options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--samples" && i + 1 < argc) {
      samples = std::atoll(argv[++i]);
    } else if (a == "--subdiv" && i + 1 < argc) {
      subdiv = std::atoi(argv[++i]);
    } else if (a == "--r" && i + 1 < argc) {
      r = std::atof(argv[++i]);
    } else if (a == "--simplifier" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v == "cgal") {
        hierarchy_options.simplifier = graspd::LevelSimplifier::kCgal;
      } else if (v == "meshopt") {
        hierarchy_options.simplify_override = &graspd::bench::SimplifyLevelWithMeshopt;
      } else if (v != "edge") {
        std::fprintf(stderr, "--simplifier must be edge, cgal or meshopt\n");
        return 2;
      }
    } else {
      mesh_path = a;
    }
  }
  const graspd::TriangleMesh mesh = graspd::bench::Subdivided(mesh_path, subdiv);
  graspd::SolverParameters params;
  params.reach_bound = r;
  hierarchy_options.coarsening_steps = params.coarsening_steps;
  hierarchy_options.top_faces = params.top_faces;
  const auto build_start = std::chrono::steady_clock::now();
  auto hierarchy = graspd::MeshHierarchy::Build(mesh, hierarchy_options);
  if (!hierarchy.ok()) {
    std::fprintf(stderr, "%s\n", std::string(hierarchy.status().message()).c_str());
    return 1;
  }
  std::printf("mesh %s: %d faces, %d levels, hierarchy built in %.3f s\n", mesh_path.c_str(),
              hierarchy->level(0).contacts.num_faces(), hierarchy->num_levels(),
              Seconds(build_start));
  std::printf(
      "parameters: m=3 mu=1 k=8 alpha=4 u=4 o=100 adaptive r=%.3f; %d seeds; sampling "
      "baseline: best of %lld reachable grasps\n",
      r, seeds, static_cast<long long>(samples));
  std::printf("%4s | %9s %9s %8s %7s | %9s %9s %8s %10s\n", "seed", "solve_s", "solve_Q", "evals",
              "fc", "sample_s", "sample_Q", "evals", "draws");

  std::vector<double> solve_s, solve_q, solve_evals, sample_s, sample_q;
  int solver_wins = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    auto run = graspd::SolveMultilevel(*hierarchy, params, {.seed = static_cast<uint64_t>(seed)});
    absl::StatusOr<graspd::SamplingResult> base = graspd::SamplingResult{};
    if (samples > 0) {
      base = graspd::SampleBestReachable(*hierarchy, params,
                                         {.samples = samples, .seed = static_cast<uint64_t>(seed)});
    }
    if (!run.ok() || !base.ok()) {
      std::fprintf(stderr, "seed %d failed\n", seed);
      return 1;
    }
    solve_s.push_back(run->seconds);
    solve_q.push_back(run->final_grasp.q);
    solve_evals.push_back(static_cast<double>(run->counters.full_evaluations));
    sample_s.push_back(base->seconds);
    sample_q.push_back(base->best.q);
    solver_wins += run->final_grasp.q > base->best.q;
    std::printf("%4d | %9.4f %9.5f %8lld %7s | %9.4f %9.5f %8lld %10lld\n", seed, run->seconds,
                run->final_grasp.q, static_cast<long long>(run->counters.full_evaluations),
                run->final_grasp.force_closed ? "yes" : "no", base->seconds, base->best.q,
                static_cast<long long>(base->counters.full_evaluations),
                static_cast<long long>(base->draws));
  }
  std::printf(
      "median solve %.4f s (max %.4f), median Q %.5f, median full evaluations %.0f (max %.0f)\n",
      Median(solve_s), *std::max_element(solve_s.begin(), solve_s.end()), Median(solve_q),
      Median(solve_evals), *std::max_element(solve_evals.begin(), solve_evals.end()));
  std::printf("median sampling %.4f s, median Q %.5f\n", Median(sample_s), Median(sample_q));
  std::printf("solver higher Q than sampling in %d of %d seeds; time ratio sampling/solver %.1fx\n",
              solver_wins, seeds, Median(sample_s) / Median(solve_s));
  return 0;
}
