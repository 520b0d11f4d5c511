// Baseline of Sec. V-E: the best of N uniformly random *reachable* grasps on the input mesh.
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "core/common/stop_token.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/search/multilevel_solver.h"
#include "core/search/solver_parameters.h"

namespace graspd {

struct SamplingOptions {
  int64_t samples = 50'000;  // N reachable grasps to compare
  uint64_t seed = 0;
  // Draws of m random faces allowed before giving up on reaching N reachable ones (a tiny r
  // can make reachable grasps very rare); 0 means 10,000 * samples.
  int64_t max_draws = 0;
  // Skip the hull of samples that a support-function bound proves cannot beat the best so far.
  // The result is identical either way; off measures the plain baseline.
  bool use_bounds = true;
  const StopToken* stop = nullptr;
};

struct SamplingResult {
  GraspReport best;               // on level 0; theta == Q since it is reachable
  int64_t reachable_samples = 0;  // < samples only if max_draws or the stop token ended it
  int64_t draws = 0;              // all random grasps drawn, reachable or not
  EvaluationCounters counters;
  double seconds = 0.0;
  bool stopped = false;
};

// Draws m distinct usable faces of level 0 uniformly (rejection: uniform over the reachable
// grasps, R <= r) until `samples` reachable ones are seen, and keeps the one of highest Q
// (first on ties). NotFound if no reachable grasp was found within max_draws.
absl::StatusOr<SamplingResult> SampleBestReachable(const MeshHierarchy& hierarchy,
                                                   const SolverParameters& params,
                                                   const SamplingOptions& options);

}  // namespace graspd
