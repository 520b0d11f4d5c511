#include "core/search/multilevel_solver.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/search/coarse_search.h"
#include "core/search/initialization.h"
#include "core/search/seeded_random.h"

namespace graspd {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

GraspReport MakeGraspReport(const MeshHierarchy& hierarchy, int level, const GraspFaces& faces,
                            const ObjectiveValue& value, double reach_bound) {
  const ContactSurface& surface = hierarchy.level(level).contacts;
  GraspReport report;
  report.level = level;
  report.faces = faces;
  for (int32_t f : faces) {
    report.contacts_N.push_back(surface.midpoint(f));
    report.contacts_O.push_back(hierarchy.frame().ToSource(surface.midpoint(f)));
    report.normals.push_back(surface.inward_normal(f));
  }
  report.q = value.q;
  report.reachability = value.reachability;
  report.theta = value.theta;
  report.force_closed = value.force_closed;
  report.reachable = value.reachability <= reach_bound;
  return report;
}

GraspReport ChooseFinalGrasp(const MeshHierarchy& hierarchy, const SolverParameters& params,
                             const LevelObjective& level0, const GraspFaces& climb_end,
                             const ObjectiveValue& climb_value) {
  // A reachable climb's end is also the best reachable grasp settled: every candidate of every
  // scan had theta <= that scan's winner <= the end's theta.
  if (params.reach_mode == ReachMode::kStrict && !IsReachable(climb_value.reachability, params) &&
      level0.best_reachable().has_value()) {
    const LevelObjective::BestReachable& best = *level0.best_reachable();
    return MakeGraspReport(hierarchy, 0, best.Faces(), best.value, params.reach_bound);
  }
  return MakeGraspReport(hierarchy, 0, climb_end, climb_value, params.reach_bound);
}

LevelReport MakeLevelReport(const MeshHierarchy& hierarchy, const SolverParameters& params, int run,
                            int level, HillClimbResult climb,
                            const EvaluationCounters& level_counters,
                            const EvaluationCounters& counters, double elapsed_seconds) {
  LevelReport report;
  report.run = run;
  report.level = level;
  report.num_levels = hierarchy.num_levels();
  report.level_faces = hierarchy.level(level).contacts.num_faces();
  report.grasp = MakeGraspReport(hierarchy, level, climb.grasp, climb.value, params.reach_bound);
  report.steps = climb.steps;
  report.moves = climb.moves;
  report.path = std::move(climb.path);
  report.level_counters = level_counters;
  report.counters = counters;
  report.elapsed_seconds = elapsed_seconds;
  return report;
}

bool BetterAnswer(const GraspReport& a, const GraspReport& b, const SolverParameters& params) {
  if (params.reach_mode == ReachMode::kStrict && a.reachable != b.reachable) return a.reachable;
  return a.theta > b.theta;
}

absl::StatusOr<RunResult> SolveMultilevelFrom(const MeshHierarchy& hierarchy,
                                              const SolverParameters& params,
                                              const GraspFaces& initial_top,
                                              const SolveOptions& options,
                                              const LevelCallback& on_level) {
  RETURN_IF_ERROR(ValidateSolverParameters(params));
  return internal::SolveMultilevelFromValidated(hierarchy, params, initial_top, options, on_level);
}

namespace internal {

absl::StatusOr<RunResult> SolveMultilevelFromValidated(const MeshHierarchy& hierarchy,
                                                       const SolverParameters& params,
                                                       const GraspFaces& initial_top,
                                                       const SolveOptions& options,
                                                       const LevelCallback& on_level) {
  const auto start = std::chrono::steady_clock::now();
  const int top = options.start_level < 0 ? hierarchy.num_levels() - 1 : options.start_level;
  if (top >= hierarchy.num_levels()) {
    return absl::InvalidArgumentError(absl::StrCat("start level ", options.start_level,
                                                   " is not a level of this hierarchy (it has ",
                                                   hierarchy.num_levels(), ")"));
  }

  RunResult run;
  run.run = options.run;
  run.seed = options.seed;
  run.start = options.init;
  run.initial_top = initial_top;
  run.start_level = top;
  QualityEvaluator evaluator;
  GraspFaces grasp = initial_top;
  for (int level = top; level >= 0; --level) {
    if (level < top) grasp = ExtendGrasp(hierarchy, grasp, level);
    LevelObjective objective(hierarchy.level(level).contacts, params, &evaluator);
    ASSIGN_OR_RETURN(
        HillClimbResult climb,
        HillClimb(objective, grasp, {.stop = options.stop, .final_level = level == 0}));
    grasp = climb.grasp;
    run.counters += objective.counters();

    if (level == 0) {
      run.final_grasp = ChooseFinalGrasp(hierarchy, params, objective, grasp, climb.value);
      if (params.reach_mode == ReachMode::kStrict && !run.final_grasp.reachable && !climb.stopped) {
        // Eq. 2's soft penalty let the climb end beyond r, and no reachable candidate was
        // evaluated on the way (bounds skip them once theta is high). A second climb from the
        // end under a steep penalty walks into R <= r first, then up in Q; a reachable grasp's
        // theta is its Q under any alpha, so what it finds is scored as the run's own.
        SolverParameters steep = params;
        steep.alpha = std::max(params.alpha, kReachRepairAlpha);
        LevelObjective repair(hierarchy.level(0).contacts, steep, &evaluator);
        ASSIGN_OR_RETURN(HillClimbResult repaired,
                         HillClimb(repair, grasp, {.stop = options.stop, .final_level = true}));
        run.counters += repair.counters();
        if (repair.best_reachable().has_value()) {
          const LevelObjective::BestReachable& best = *repair.best_reachable();
          run.final_grasp =
              MakeGraspReport(hierarchy, 0, best.Faces(), best.value, params.reach_bound);
        }
      }
    }
    const bool stopped = climb.stopped;
    LevelReport report = MakeLevelReport(hierarchy, params, options.run, level, std::move(climb),
                                         objective.counters(), run.counters, SecondsSince(start));
    if (on_level) on_level(report);
    run.levels.push_back(std::move(report));
    if (stopped) {
      // Finish the descent without refining so the caller still gets a level-0 grasp.
      run.stopped = true;
      for (int l = level - 1; l >= 0; --l) grasp = ExtendGrasp(hierarchy, grasp, l);
      LevelObjective finest(hierarchy.level(0).contacts, params, &evaluator);
      const ObjectiveValue value = finest.Evaluate(grasp);
      if (level > 0) run.final_grasp = ChooseFinalGrasp(hierarchy, params, finest, grasp, value);
      run.counters += finest.counters();
      run.seconds = SecondsSince(start);
      return run;
    }
  }
  run.seconds = SecondsSince(start);
  return run;
}

}  // namespace internal

absl::StatusOr<RunResult> SolveMultilevel(const MeshHierarchy& hierarchy,
                                          const SolverParameters& params,
                                          const SolveOptions& options,
                                          const LevelCallback& on_level) {
  RETURN_IF_ERROR(ValidateSolverParameters(params));
  const int top = hierarchy.num_levels() - 1;
  const HierarchyLevel& top_level = hierarchy.level(top);
  GraspFaces initial;
  switch (options.init) {
    case InitMethod::kRandom: {
      SeededRandom random(options.seed);
      ASSIGN_OR_RETURN(initial, RandomGrasp(top_level.contacts, params.contacts, random));
      break;
    }
    case InitMethod::kGiven: {
      ASSIGN_OR_RETURN(initial,
                       GivenInitialGrasp(hierarchy, params.contacts, options.initial_faces));
      break;
    }
    case InitMethod::kKMeans: {
      QualityEvaluator evaluator;
      LevelObjective objective(top_level.contacts, params, &evaluator);
      ASSIGN_OR_RETURN(std::vector<GraspFaces> starts,
                       KMeansStarts(top_level, objective, options.seed,
                                    kKMeansMaxGraspsPerCombination, options.stop));
      initial = *std::max_element(
          starts.begin(), starts.end(), [&](const GraspFaces& a, const GraspFaces& b) {
            return objective.Evaluate(a).theta < objective.Evaluate(b).theta;
          });
      break;
    }
    case InitMethod::kPolish:
      return absl::InvalidArgumentError("polish is not an initialisation");
    case InitMethod::kCoarseBest: {
      ASSIGN_OR_RETURN(CoarseStartsResult starts,
                       CoarseStarts(hierarchy, params, options.seed, 1, options.stop));
      SolveOptions from = options;
      from.start_level = starts.level;
      return internal::SolveMultilevelFromValidated(hierarchy, params, starts.grasps.front(), from,
                                                    on_level);
    }
  }
  SolveOptions from = options;
  from.start_level = -1;
  return internal::SolveMultilevelFromValidated(hierarchy, params, initial, from, on_level);
}

}  // namespace graspd
