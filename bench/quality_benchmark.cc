// QualityEvaluator vs the qhull oracle on the reference vectors' m = 3, k = 8 grasps,
// force-closed and not separately. Prints the per-call qhull/fast ratio at the end (from the
// medians when run with --benchmark_repetitions).
//
//   quality_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "core/quality/contact_wrenches.h"
#include "core/quality/grasp_quality.h"
#include "core/quality/qhull_quality.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

struct Grasps {
  std::vector<std::vector<Vec6>> closed;
  std::vector<std::vector<Vec6>> open;
};

const Grasps& ReferenceGrasps() {
  static const Grasps* const grasps = [] {
    auto* g = new Grasps;
    for (const auto& v : testing::LoadQualityVectors()) {
      if (v.contacts.size() != 3 || v.k != 8) continue;
      FrictionModel model;
      model.mu = v.mu;
      model.cone_edges = v.k;
      model.center_of_mass = v.com;
      model.torque_scale = v.rho;
      (v.force_closed ? g->closed : g->open).push_back(GraspWrenches(v.contacts, v.normals, model));
    }
    return g;
  }();
  return *grasps;
}

const std::vector<std::vector<Vec6>>& Select(bool closed) {
  return closed ? ReferenceGrasps().closed : ReferenceGrasps().open;
}

void BM_Fast(benchmark::State& state) {
  const auto& grasps = Select(state.range(0) != 0);
  QualityEvaluator evaluator;
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(evaluator.Evaluate(grasps[i]));
    if (++i == grasps.size()) i = 0;
  }
  // Work per evaluation (diagnostics of the inner polytope's growth).
  const QualityEvaluator::Stats& stats = evaluator.stats();
  const double evaluations = static_cast<double>(std::max(1LL, stats.evaluations));
  state.counters["points"] = static_cast<double>(stats.points_added) / evaluations;
  state.counters["facets"] = static_cast<double>(stats.facets_created) / evaluations;
  state.counters["planes"] = static_cast<double>(stats.planes_computed) / evaluations;
  state.SetLabel(std::to_string(grasps.size()) + " grasps");
}

void BM_Qhull(benchmark::State& state) {
  const auto& grasps = Select(state.range(0) != 0);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(QhullQuality(grasps[i]));
    if (++i == grasps.size()) i = 0;
  }
  state.SetLabel(std::to_string(grasps.size()) + " grasps");
}

BENCHMARK(BM_Fast)->ArgName("closed")->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Qhull)->ArgName("closed")->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

// Console output plus a record of each benchmark's (median) real time per call.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& reports) override {
    ConsoleReporter::ReportRuns(reports);
    for (const Run& run : reports) {
      const bool aggregate = run.run_type == Run::RT_Aggregate;
      if (aggregate && run.aggregate_name != "median") continue;
      const std::string name = run.run_name.function_name + "/" + run.run_name.args;
      // Prefer the median over single runs.
      if (aggregate || times_.count(name) == 0 || !has_median_[name]) {
        times_[name] = {run.GetAdjustedRealTime(), run.GetAdjustedCPUTime()};
        has_median_[name] = aggregate;
      }
    }
  }
  void PrintRatios() const {
    for (const char* arg : {"closed:1", "closed:0"}) {
      const auto fast = times_.find(std::string("BM_Fast/") + arg);
      const auto qhull = times_.find(std::string("BM_Qhull/") + arg);
      if (fast == times_.end() || qhull == times_.end()) continue;
      std::printf(
          "%s: fast %.3f us/eval, qhull %.1f us/eval, qhull/fast = %.0fx (real time); "
          "cpu time %.3f vs %.1f us, %.0fx\n",
          std::string(arg) == "closed:1" ? "force-closed" : "not force-closed", fast->second.real,
          qhull->second.real, qhull->second.real / fast->second.real, fast->second.cpu,
          qhull->second.cpu, qhull->second.cpu / fast->second.cpu);
    }
  }

 private:
  struct Times {
    double real;
    double cpu;
  };
  std::map<std::string, Times> times_;
  std::map<std::string, bool> has_median_;
};

}  // namespace
}  // namespace graspd

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  graspd::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatios();
  benchmark::Shutdown();
  return 0;
}
