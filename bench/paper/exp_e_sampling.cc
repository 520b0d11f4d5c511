// Sec. V-E (Fig. 10): ours (adaptive, 4 coarsening steps, random start) against the best of
// 50,000 random reachable grasps of the input mesh, r = 0.133, 100 runs each, wall time of each,
// on every object (the paper ran the plane only).
#include <cstdio>
#include <functional>

#include "bench/paper/experiments.h"
#include "core/baselines/random_sampling.h"
#include "core/search/executor.h"
#include "core/search/seeded_random.h"

namespace graspd::paper {

namespace {

// `count` sampling batches (batch i: seed RestartSeed(seed, i)) on `threads` threads.
std::vector<SamplingResult> SampleBatches(const MeshHierarchy& hierarchy,
                                          const SolverParameters& params, int count,
                                          int64_t samples, bool use_bounds, uint64_t seed,
                                          int threads) {
  std::vector<absl::StatusOr<SamplingResult>> results(count);
  std::vector<std::function<void()>> tasks;
  for (int i = 0; i < count; ++i) {
    tasks.push_back([&, i] {
      SamplingOptions options;
      options.samples = samples;
      options.seed = RestartSeed(seed, i);
      options.use_bounds = use_bounds;
      results[i] = SampleBestReachable(hierarchy, params, options);
    });
  }
  ThreadExecutor(threads).RunAll(std::move(tasks));
  std::vector<SamplingResult> out;
  for (auto& r : results) out.push_back(OrDie(std::move(r), "random sampling"));
  return out;
}

Json BatchesJson(const std::vector<SamplingResult>& batches, const SolverParameters& params) {
  Json out = Json::array();
  for (const SamplingResult& b : batches) {
    out.push_back({{"q", Round(b.best.q)},
                   {"reachability", Round(b.best.reachability)},
                   {"reachable", b.best.reachability <= params.reach_bound},
                   {"force_closed", b.best.force_closed},
                   {"reachable_samples", b.reachable_samples},
                   {"draws", b.draws},
                   {"full_evals", b.counters.full_evaluations},
                   {"seconds", Round(b.seconds)}});
  }
  return out;
}

}  // namespace

Json RunSampling(const HarnessConfig& config, MeshCache& cache,
                 const std::map<std::string, Json>&) {
  SolverParameters params = PaperSolverParameters();
  params.reach_bound = 0.133;
  params.eta = 1;
  params.adaptive = true;
  params.coarsening_steps = 4;
  params.top_faces = config.top_faces;
  const int runs_count = config.Starts(100, 4);
  const int64_t samples = config.quick ? 2'000 : 50'000;
  const uint64_t seed = config.ExperimentSeed('E');

  Json objects = Json::array();
  for (const PaperObject& object : PaperObjects(config)) {
    const MeshHierarchy& hierarchy = cache.Hierarchy(object.mesh, params.coarsening_steps);
    const std::vector<RunResult> runs =
        RunRandomStarts(hierarchy, params, runs_count, seed, config.threads);
    const std::vector<SamplingResult> batches =
        SampleBatches(hierarchy, params, runs_count, samples, true, seed, config.threads);
    // The library skips the hull of samples a bound proves cannot win (same result). A few
    // batches without that skipping time the plain baseline the paper ran (every sample's Q).
    const std::vector<SamplingResult> plain =
        SampleBatches(hierarchy, params, config.Starts(4, 1), samples, false, seed, config.threads);
    std::fprintf(stderr, "  E %s: %zu runs, %zu batches of %lld, %zu plain batches\n",
                 object.paper_name.c_str(), runs.size(), batches.size(),
                 static_cast<long long>(samples), plain.size());
    objects.push_back({{"object", ObjectJson(object, hierarchy)},
                       {"hierarchy", HierarchyJson(hierarchy)},
                       {"ours", RunsJson(hierarchy, params, runs)},
                       {"sampling", BatchesJson(batches, params)},
                       {"sampling_plain", BatchesJson(plain, params)}});
  }
  return {{"experiment", "E"},
          {"figures", {"fig10"}},
          {"params", ParamsJson(params)},
          {"samples_per_batch", samples},
          {"threads", config.threads},
          {"objects", objects}};
}

}  // namespace graspd::paper
