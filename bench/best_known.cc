// Best-known answers: for each bundled mesh and reachability bound, the best reachable level-0
// grasp that long budget searches find, written as JSON (tests/data/best_known.json is this
// program's output, committed with its command). Every other result can then say how close it
// is; the faces are committed so anyone can re-evaluate the Q (tests/bench/best_known_test.cc
// does, with the fast evaluator and the qhull oracle).
//
// The searches use evaluation budgets, not wall time, so their results depend only on the
// arguments and the code (the hierarchy's levels, the planner): the same command on the same
// commit gives the same searches on any machine.
//
//   best_known [--evaluations N] [--meshes a.obj,b.obj] [--r 0.133,0.5] [--threads T]
//              [--keep-better PREVIOUS.json] [--out FILE]
//
// A best-known Q is a lower bound on the optimum, so it should only ever rise: with
// --keep-better, an entry of PREVIOUS (same mesh, r, contacts, mu, cone edges) whose Q beats
// this run's best is kept, grasp and provenance ("found_in": the command and commit that found
// it), next to this run's searches. The committed faces let anyone re-evaluate every entry.
//
// Per mesh and bound, three budget searches of N exact evaluations each (default 1,000,000),
// with the service's defaults (strict reach, m = 3, mu = 1, k = 8) and eta = 1, 2 and 3 for the
// runs (the budget polishes its best answer with eta + 1 and eta + 2); the best answer wins.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "bench/bench_meshes.h"
#include "core/search/budget_planner.h"
#include "nlohmann/json.hpp"

namespace {

[[noreturn]] void Die(const std::string& what, const absl::Status& status) {
  std::fprintf(stderr, "best_known: %s: %s\n", what.c_str(), std::string(status.message()).c_str());
  std::exit(1);
}

std::vector<std::string> SplitList(const std::string& text) {
  return absl::StrSplit(text, ',', absl::SkipEmpty());
}

}  // namespace

int main(int argc, char** argv) {
  int64_t evaluations = 1'000'000;
  std::vector<std::string> meshes = {"stanford-bunny.obj", "fandisk.obj", "spot.obj", "homer.obj"};
  std::vector<double> bounds = {0.133, 0.5};
  const std::vector<int> etas = {1, 2, 3};
  int threads = 2;
  std::string out_path;
  std::string previous_path;
  std::vector<std::string> command = {"best_known"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "best_known: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--evaluations") {
      const std::string v = value();
      if (!absl::SimpleAtoi(v, &evaluations) || evaluations <= 0) {
        std::fprintf(stderr, "best_known: --evaluations must be a positive count\n");
        return 2;
      }
      command.insert(command.end(), {a, v});
    } else if (a == "--meshes") {
      const std::string v = value();
      meshes = SplitList(v);
      command.insert(command.end(), {a, v});
    } else if (a == "--r") {
      const std::string v = value();
      bounds.clear();
      for (const std::string& part : SplitList(v)) {
        double r;
        if (!absl::SimpleAtod(part, &r) || !(r > 0)) {
          std::fprintf(stderr, "best_known: --r takes positive bounds, e.g. 0.133,0.5\n");
          return 2;
        }
        bounds.push_back(r);
      }
      command.insert(command.end(), {a, v});
    } else if (a == "--threads") {
      threads = std::max(1, std::atoi(value().c_str()));  // does not change the output
    } else if (a == "--keep-better") {
      previous_path = value();
      command.insert(command.end(), {a, previous_path});
    } else if (a == "--out") {
      out_path = value();
    } else {
      std::fprintf(stderr,
                   "usage: best_known [--evaluations N] [--meshes a.obj,b.obj] [--r 0.133,0.5] "
                   "[--threads T] [--keep-better PREVIOUS.json] [--out FILE]\n");
      return 2;
    }
  }

  nlohmann::json previous = nlohmann::json::array();
  if (!previous_path.empty()) {
    std::ifstream in(previous_path);
    nlohmann::json doc = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (!in || doc.is_discarded() || !doc.contains("entries") || !doc["entries"].is_array()) {
      std::fprintf(stderr, "best_known: --keep-better %s is not a best_known file\n",
                   previous_path.c_str());
      return 2;
    }
    previous = doc["entries"];
  }
  const std::string this_command = absl::StrJoin(command, " ");
  graspd::ThreadExecutor executor(threads);
  nlohmann::json entries = nlohmann::json::array();
  for (const std::string& name : meshes) {
    const graspd::TriangleMesh mesh = graspd::bench::LoadOrDie(name);
    auto hierarchy = graspd::MeshHierarchy::Build(mesh, {4, 100});
    if (!hierarchy.ok()) Die(name, hierarchy.status());
    for (double r : bounds) {
      graspd::SolverParameters params;
      params.reach_bound = r;
      nlohmann::json searches = nlohmann::json::array();
      graspd::GraspReport best;
      std::string best_search;
      for (int eta : etas) {
        graspd::SolverParameters p = params;
        p.eta = eta;
        const auto start = std::chrono::steady_clock::now();
        auto plan = graspd::PlanWithinBudget(
            *hierarchy, p,
            {.seed = 2014, .budget = {.evaluations = evaluations}, .workers = threads}, executor);
        if (!plan.ok()) Die(name + " eta=" + std::to_string(eta), plan.status());
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const graspd::RunResult& best_run = plan->runs.best();
        const graspd::GraspReport& grasp = best_run.final_grasp;
        const std::string label = "budget eta=" + std::to_string(eta);
        std::fprintf(stderr, "%s r=%.3f %s: Q %.6f%s from run %d (%s), %zu runs, %.0f s\n",
                     name.c_str(), r, label.c_str(), grasp.q,
                     grasp.reachable ? "" : " (unreachable)", best_run.run,
                     std::string(graspd::InitMethodName(best_run.start)).c_str(),
                     plan->runs.runs.size(), seconds);
        searches.push_back({{"search", label},
                            {"q", grasp.q},
                            {"reachable", grasp.reachable},
                            {"runs", plan->runs.runs.size()},
                            {"best_run", best_run.run},
                            {"best_run_start", std::string(graspd::InitMethodName(best_run.start))},
                            {"evaluations", plan->evaluations}});
        if (grasp.reachable && (best_search.empty() || grasp.q > best.q)) {
          best = grasp;
          best_search = label;
        }
      }
      if (best_search.empty()) {
        std::fprintf(stderr, "best_known: no reachable grasp on %s at r = %g\n", name.c_str(), r);
        return 1;
      }
      nlohmann::json entry = {{"mesh", name},
                              {"r", r},
                              {"contacts", params.contacts},
                              {"mu", params.friction.mu},
                              {"cone_edges", params.friction.cone_edges},
                              {"q", best.q},
                              {"reachability", best.reachability},
                              {"faces", best.faces},
                              {"found_by", best_search},
                              {"found_in", this_command},
                              {"searches", searches}};
      for (const nlohmann::json& old : previous) {
        const bool same = old.value("mesh", "") == name && old.value("r", 0.0) == r &&
                          old.value("contacts", 0) == params.contacts &&
                          old.value("mu", 0.0) == params.friction.mu &&
                          old.value("cone_edges", 0) == params.friction.cone_edges;
        if (!same || !(old.value("q", 0.0) > best.q)) continue;
        for (const char* key : {"q", "reachability", "faces", "found_by"}) entry[key] = old[key];
        entry["found_in"] = old.value("found_in", previous_path);
        std::fprintf(stderr, "%s r=%.3f: kept %s's Q %.6f (this run's best: %.6f)\n", name.c_str(),
                     r, previous_path.c_str(), old.value("q", 0.0), best.q);
      }
      entries.push_back(std::move(entry));
    }
  }
  nlohmann::json doc = {
      {"what",
       "Best-known Q_mu of a reachable level-0 grasp per bundled mesh and bound r (strict reach; "
       "faces are level-0 face indices, i.e. the mesh's own faces in file order)"},
      {"command", this_command},
      {"evaluations_per_search", evaluations},
      {"entries", entries}};
  const std::string text = doc.dump(1) + "\n";
  if (out_path.empty()) {
    std::fputs(text.c_str(), stdout);
  } else {
    std::ofstream(out_path) << text;
  }
  return 0;
}
