#include "core/search/restarts.h"

#include <optional>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/search/coarse_search.h"
#include "core/search/initialization.h"
#include "core/search/seeded_random.h"

namespace graspd {

absl::StatusOr<RestartsResult> RunRestarts(const MeshHierarchy& hierarchy,
                                           const SolverParameters& params,
                                           const RestartOptions& options, Executor& executor,
                                           const LevelCallback& on_level) {
  RETURN_IF_ERROR(ValidateSolverParameters(params));  // once: the runs do not check again
  if (options.restarts < 1 || options.restarts > 10'000) {
    return absl::InvalidArgumentError(absl::StrCat(
        "restarts = ", options.restarts, " is out of range: it must be from 1 to 10,000."));
  }
  const int top = hierarchy.num_levels() - 1;

  // Every run's start, decided up front so runs are independent: on the top level, except for
  // coarse starts (on the level the coarse search chose).
  std::vector<GraspFaces> starts;
  std::vector<uint64_t> seeds;
  int start_level = top;
  switch (options.init) {
    case InitMethod::kRandom:
      for (int i = 0; i < options.restarts; ++i) {
        seeds.push_back(RestartSeed(options.seed, i));
        SeededRandom random(seeds.back());
        ASSIGN_OR_RETURN(GraspFaces g,
                         RandomGrasp(hierarchy.level(top).contacts, params.contacts, random));
        starts.push_back(std::move(g));
      }
      break;
    case InitMethod::kKMeans: {
      QualityEvaluator evaluator;
      LevelObjective objective(hierarchy.level(top).contacts, params, &evaluator);
      ASSIGN_OR_RETURN(starts, KMeansStarts(hierarchy.level(top), objective, options.seed,
                                            kKMeansMaxGraspsPerCombination, options.stop));
      seeds.assign(starts.size(), options.seed);
      break;
    }
    case InitMethod::kPolish:
      return absl::InvalidArgumentError("polish is not an initialisation");
    case InitMethod::kCoarseBest: {
      ASSIGN_OR_RETURN(CoarseStartsResult coarse,
                       CoarseStarts(hierarchy, params, options.seed, kCoarseStarts, options.stop));
      starts = std::move(coarse.grasps);
      start_level = coarse.level;
      seeds.assign(starts.size(), options.seed);
      break;
    }
    case InitMethod::kGiven: {
      ASSIGN_OR_RETURN(GraspFaces g,
                       GivenInitialGrasp(hierarchy, params.contacts, options.initial_faces));
      starts.push_back(std::move(g));
      seeds.push_back(options.seed);
      break;
    }
  }

  std::vector<std::optional<absl::StatusOr<RunResult>>> results(starts.size());
  std::vector<std::function<void()>> tasks;
  for (size_t i = 0; i < starts.size(); ++i) {
    tasks.push_back([&, i] {
      // Once stopped, runs that have not started are skipped: they would only be cut short.
      if (options.stop != nullptr && options.stop->StopRequested()) return;
      SolveOptions solve;
      solve.init = options.init;
      solve.seed = seeds[i];
      solve.run = static_cast<int>(i);
      solve.stop = options.stop;
      solve.start_level = start_level;
      results[i] =
          internal::SolveMultilevelFromValidated(hierarchy, params, starts[i], solve, on_level);
    });
  }
  executor.RunAll(std::move(tasks));

  RestartsResult out;
  for (auto& r : results) {
    if (!r.has_value()) {
      ++out.skipped_runs;
      continue;
    }
    if (!r->ok()) return r->status();
    out.runs.push_back(std::move(**r));
  }
  if (out.runs.empty()) {
    return absl::CancelledError("the plan was stopped before any run started");
  }
  for (size_t i = 1; i < out.runs.size(); ++i) {
    if (BetterAnswer(out.runs[i].final_grasp, out.runs[out.best_run].final_grasp, params)) {
      out.best_run = static_cast<int>(i);
    }
  }
  return out;
}

std::string AnswerWarning(const RestartsResult& result, const SolverParameters& params) {
  const GraspReport& best = result.best().final_grasp;
  if (params.reach_mode != ReachMode::kStrict || best.reachable) return "";
  return absl::StrCat("no reachable grasp was found: every grasp evaluated on level 0 has R > r = ",
                      params.reach_bound, " (the best has R = ", best.reachability,
                      "); raise r (reach_bound), run more restarts, or plan with init kmeans");
}

}  // namespace graspd
