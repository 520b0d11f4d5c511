// Plans with 2 to 8 point contacts: the automatic neighbourhood (max_moved_contacts = 0) side by
// side with fixed K-contact moves and the paper's full product (K = m), same seeds, one core.
// Prints, per contact count and neighbourhood, the median and maximum run time, the median and
// mean Q, the reachable share and the median exact evaluations. Usage:
//   contacts_benchmark [MESH] [--seeds N] [--r R] [--contacts 2,3,4,...] [--moved 0,1,2,...]
//                      [--full-up-to M]
// Defaults: stanford-bunny.obj, 20 seeds, r = 0.5, m = 2..8, neighbourhoods auto, 1, 2, 3 and
// the full product, the full product only for m <= 4 (m = 5 takes ~1 minute a run, more hours).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "bench/bench_meshes.h"
#include "core/search/multilevel_solver.h"

namespace {

using graspd::bench::Median;

std::vector<int> ParseList(const std::string& text) {
  std::vector<int> out;
  for (absl::string_view part : absl::StrSplit(text, ',')) {
    int v = 0;
    if (absl::SimpleAtoi(part, &v)) out.push_back(v);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string mesh_path = "stanford-bunny.obj";
  int seeds = 20;
  double r = 0.5;
  std::vector<int> contact_counts = {2, 3, 4, 5, 6, 7, 8};
  std::vector<int> moved = {0, 1, 2, 3, graspd::kMaxContacts};
  int full_up_to = 4;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--r" && i + 1 < argc) {
      r = std::atof(argv[++i]);
    } else if (a == "--contacts" && i + 1 < argc) {
      contact_counts = ParseList(argv[++i]);
    } else if (a == "--moved" && i + 1 < argc) {
      moved = ParseList(argv[++i]);
    } else if (a == "--full-up-to" && i + 1 < argc) {
      full_up_to = std::atoi(argv[++i]);
    } else {
      mesh_path = a;
    }
  }
  const graspd::TriangleMesh mesh = graspd::bench::LoadOrDie(mesh_path);
  auto hierarchy = graspd::MeshHierarchy::Build(mesh, {4, 100});
  if (!hierarchy.ok()) {
    std::fprintf(stderr, "%s\n", std::string(hierarchy.status().message()).c_str());
    return 1;
  }
  std::printf(
      "mesh %s: %d faces, %d levels; r=%.3f mu=1 k=8 alpha=4 u=4 o=100 eta=1 adaptive, "
      "strict reach; %d seeds (seed i for every row)\n",
      mesh_path.c_str(), hierarchy->level(0).contacts.num_faces(), hierarchy->num_levels(), r,
      seeds);
  std::printf("%2s %-6s | %8s %8s | %8s %8s | %6s | %9s\n", "m", "moves", "med_s", "max_s", "med_Q",
              "mean_Q", "reach", "med_evals");
  for (int m : contact_counts) {
    for (int k : moved) {
      // K >= m is the full product: print it once, as "full".
      if (k >= m && k != graspd::kMaxContacts) continue;
      if (k == graspd::kMaxContacts && m > full_up_to) continue;
      graspd::SolverParameters params;
      params.contacts = m;
      params.reach_bound = r;
      params.max_moved_contacts = k;
      params.max_candidates_per_step = 10'000'000'000;
      std::vector<double> seconds, q, evals;
      int reachable = 0;
      for (int seed = 0; seed < seeds; ++seed) {
        auto run =
            graspd::SolveMultilevel(*hierarchy, params, {.seed = static_cast<uint64_t>(seed)});
        if (!run.ok()) {
          std::fprintf(stderr, "m=%d moved=%d seed %d: %s\n", m, k, seed,
                       std::string(run.status().message()).c_str());
          return 1;
        }
        seconds.push_back(run->seconds);
        q.push_back(run->final_grasp.q);
        evals.push_back(static_cast<double>(run->counters.full_evaluations));
        reachable += run->final_grasp.reachable;
      }
      double mean_q = 0;
      for (double v : q) mean_q += v / static_cast<double>(q.size());
      const std::string label = k == graspd::kMaxContacts ? "full"
                                : k == 0                  ? "auto"
                                                          : std::to_string(k);
      std::printf("%2d %-6s | %8.4f %8.4f | %8.5f %8.5f | %3d/%-2d | %9.0f\n", m, label.c_str(),
                  Median(seconds), *std::max_element(seconds.begin(), seconds.end()), Median(q),
                  mean_q, reachable, seeds, Median(evals));
      std::fflush(stdout);
    }
  }
  return 0;
}
