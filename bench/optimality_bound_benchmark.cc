// The certified upper bound on the best reachable Q (core/certificate) against time, on the
// input meshes (level 0): per mesh, r and contact model, the bound and the gap
// (bound - Q) / bound after 0.1, 1 and 10 s, with the nodes split and exact evaluations by then.
// Q and the search's incumbent are seeded by one multilevel planner run (seed 1); the bound's
// own best grasp is printed too. One core. Usage:
//   optimality_bound_benchmark [MESH ...] [--seconds S] [--unseeded]
// Defaults: the four bundled meshes, 10 s; --unseeded starts the incumbent at 0 (the bound's
// own evaluations only; the gap is still against the planner's Q).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/bench_meshes.h"
#include "core/certificate/optimality_bound.h"
#include "core/search/multilevel_solver.h"

namespace {

struct Model {
  const char* name;
  int contacts;
  graspd::ContactModel contact_model;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> meshes;
  double seconds = 10;
  bool seeded = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else if (a == "--unseeded") {
      seeded = false;
    } else {
      meshes.push_back(a);
    }
  }
  if (meshes.empty()) meshes = {"stanford-bunny.obj", "fandisk.obj", "spot.obj", "homer.obj"};
  const Model models[] = {{"m3 point", 3, graspd::ContactModel::kPoint},
                          {"m2 soft", 2, graspd::ContactModel::kSoftFinger}};
  std::printf("mu=1 k=8 gamma=0.05 (soft); incumbent %s; checkpoints 0.1 1 %g s\n",
              seeded ? "seeded by one planner run (seed 1)" : "unseeded", seconds);
  std::printf("%-18s %5s %-8s | %7s | %-26s | %-26s | %-26s | %7s\n", "mesh", "r", "model",
              "plan_Q", "0.1 s: bound gap nodes", "1 s: bound gap nodes",
              "end: bound gap nodes evals", "own_Q");
  for (const std::string& mesh_path : meshes) {
    const graspd::TriangleMesh mesh = graspd::bench::LoadOrDie(mesh_path);
    auto hierarchy = graspd::MeshHierarchy::Build(mesh, {4, 100});
    if (!hierarchy.ok()) {
      std::fprintf(stderr, "%s\n", std::string(hierarchy.status().message()).c_str());
      return 1;
    }
    for (double r : {0.133, 0.5}) {
      for (const Model& model : models) {
        graspd::SolverParameters params;
        params.contacts = model.contacts;
        params.reach_bound = r;
        params.friction.contact_model = model.contact_model;
        params.friction.torsional_friction = 0.05;
        auto plan = graspd::SolveMultilevel(*hierarchy, params, {.seed = 1});
        if (!plan.ok()) {
          std::fprintf(stderr, "%s\n", std::string(plan.status().message()).c_str());
          return 1;
        }
        const double plan_q = plan->final_grasp.reachable ? plan->final_grasp.q : 0.0;
        std::vector<graspd::BoundProgress> trace;
        graspd::BoundOptions options{
            .max_seconds = seconds,
            .known_q = seeded ? plan_q : 0.0,
            .on_progress = [&](const graspd::BoundProgress& p) { trace.push_back(p); }};
        auto bound = graspd::CertifyOptimalityBound(hierarchy->level(0).contacts, params, options);
        if (!bound.ok()) {
          std::fprintf(stderr, "%s\n", std::string(bound.status().message()).c_str());
          return 1;
        }
        // The bound reported last before a checkpoint holds at it (bounds only tighten).
        auto at = [&](double t) {
          graspd::BoundProgress last = trace.front();
          for (const graspd::BoundProgress& p : trace) {
            if (p.seconds <= t) last = p;
          }
          return last;
        };
        const double q = std::max(plan_q, bound->best_q);
        const graspd::BoundProgress p01 = at(0.1), p1 = at(1.0);
        std::printf(
            "%-18s %5.3f %-8s | %7.4f | %7.4f %4.0f%% %10lld | %7.4f %4.0f%% %10lld | %7.4f "
            "%4.0f%% "
            "%7lld %7lld | %7.4f\n",
            mesh_path.c_str(), r, model.name, plan_q, p01.upper_bound,
            100 * graspd::OptimalityGap(p01.upper_bound, q), static_cast<long long>(p01.nodes),
            p1.upper_bound, 100 * graspd::OptimalityGap(p1.upper_bound, q),
            static_cast<long long>(p1.nodes), bound->upper_bound,
            100 * graspd::OptimalityGap(bound->upper_bound, q),
            static_cast<long long>(bound->nodes), static_cast<long long>(bound->evaluations),
            bound->best_q);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
