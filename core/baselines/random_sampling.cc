#include "core/baselines/random_sampling.h"

#include <algorithm>
#include <chrono>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/quality/grasp_quality.h"
#include "core/search/initialization.h"
#include "core/search/level_objective.h"
#include "core/search/seeded_random.h"

namespace graspd {
namespace {

constexpr int kBoundDirections = 32;  // the most recent witnesses (the best grasp's among them)

}  // namespace

absl::StatusOr<SamplingResult> SampleBestReachable(const MeshHierarchy& hierarchy,
                                                   const SolverParameters& params,
                                                   const SamplingOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  RETURN_IF_ERROR(ValidateSolverParameters(params));
  if (options.samples < 1 || options.samples > 100'000'000) {
    return absl::InvalidArgumentError(absl::StrCat(
        "samples = ", options.samples, " is out of range: it must be from 1 to 100,000,000."));
  }
  const ContactSurface& surface = hierarchy.level(0).contacts;
  const int m = params.contacts;
  if (surface.num_usable() < m) {
    return absl::FailedPreconditionError(absl::StrCat(
        "the mesh has ", surface.num_usable(), " usable faces, fewer than ", m, " contacts."));
  }
  const int64_t max_draws = options.max_draws > 0 ? options.max_draws : 10'000 * options.samples;

  QualityEvaluator evaluator;
  LevelObjective objective(surface, params, &evaluator);
  SeededRandom random(options.seed);
  SamplingResult result;
  GraspFaces best;
  ObjectiveValue best_value{-std::numeric_limits<double>::infinity(), 0, 0, false};
  std::vector<Vec6> directions;  // unit witnesses, newest last
  std::array<int32_t, kMaxContacts> faces{}, sorted{};

  while (result.reachable_samples < options.samples && result.draws < max_draws) {
    if ((result.draws & 0xFFFF) == 0 && options.stop != nullptr && options.stop->StopRequested()) {
      result.stopped = true;
      break;
    }
    ++result.draws;
    for (int i = 0; i < m; ++i) {
      faces[i] = static_cast<int32_t>(random.UniformIndex(surface.num_faces()));
    }
    bool usable = true;
    for (int i = 0; i < m; ++i) usable = usable && surface.usable(faces[i]);
    if (!usable || !SortDistinct(absl::MakeConstSpan(faces.data(), m), &sorted)) continue;
    const absl::Span<const int32_t> s(sorted.data(), m);
    if (objective.SortedReachability(s) > params.reach_bound) continue;
    ++result.reachable_samples;

    // Reachable, so theta = Q: a bound at or below the best Q so far settles the sample.
    // Newest directions first (the best grasp's witness is among the newest), stopping as
    // soon as the bound is low enough.
    double bound = std::numeric_limits<double>::infinity();
    if (options.use_bounds) {
      for (auto u = directions.rbegin(); u != directions.rend() && bound > best_value.theta; ++u) {
        double h = -std::numeric_limits<double>::infinity();
        for (int32_t f : s) h = std::max(h, SupportValue(objective.FaceWrenches(f), *u));
        bound = std::min(bound, h);
      }
    }
    ObjectiveValue value;
    const int64_t before = objective.counters().full_evaluations;
    if (!objective.EvaluateIfAbove(s, bound, best_value.theta, &value)) continue;
    if (objective.counters().full_evaluations != before &&
        std::abs(objective.last_witness().squaredNorm() - 1.0) < 1e-6) {
      directions.push_back(objective.last_witness());
      if (static_cast<int>(directions.size()) > kBoundDirections) {
        directions.erase(directions.begin());
      }
    }
    if (value.theta > best_value.theta) {
      best_value = value;
      best.assign(faces.begin(), faces.begin() + m);
    }
  }
  if (best.empty()) {
    return absl::NotFoundError(absl::StrCat("no reachable grasp (R <= r = ", params.reach_bound,
                                            ") in ", result.draws,
                                            " random draws; raise r or max_draws."));
  }
  result.best = MakeGraspReport(hierarchy, 0, best, best_value, params.reach_bound);
  result.counters = objective.counters();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace graspd
