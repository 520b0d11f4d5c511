#include "core/search/multilevel_solver.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/search/initialization.h"
#include "core/search/seeded_random.h"

namespace graspd {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

GraspReport MakeGraspReport(const MeshHierarchy& hierarchy, int level, const GraspFaces& faces,
                            const ObjectiveValue& value) {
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
  return report;
}

absl::StatusOr<RunResult> SolveMultilevelFrom(const MeshHierarchy& hierarchy,
                                              const SolverParameters& params,
                                              const GraspFaces& initial_top,
                                              const SolveOptions& options,
                                              const LevelCallback& on_level) {
  const auto start = std::chrono::steady_clock::now();
  RETURN_IF_ERROR(ValidateSolverParameters(params));
  const int top = hierarchy.num_levels() - 1;

  RunResult run;
  run.run = options.run;
  run.seed = options.seed;
  run.initial_top = initial_top;
  QualityEvaluator evaluator;
  GraspFaces grasp = initial_top;
  for (int level = top; level >= 0; --level) {
    if (level < top) grasp = ExtendGrasp(hierarchy, grasp, level);
    LevelObjective objective(hierarchy.level(level).contacts, params, &evaluator);
    ASSIGN_OR_RETURN(HillClimbResult climb, HillClimb(objective, grasp, options.stop));
    grasp = climb.grasp;
    run.counters += objective.counters();

    LevelReport report;
    report.run = options.run;
    report.level = level;
    report.num_levels = hierarchy.num_levels();
    report.level_faces = hierarchy.level(level).contacts.num_faces();
    report.grasp = MakeGraspReport(hierarchy, level, grasp, climb.value);
    report.steps = climb.steps;
    report.moves = climb.moves;
    report.path = std::move(climb.path);
    report.level_counters = objective.counters();
    report.counters = run.counters;
    report.elapsed_seconds = SecondsSince(start);
    if (on_level) on_level(report);
    run.levels.push_back(std::move(report));
    if (climb.stopped) {
      // Finish the descent without refining so the caller still gets a level-0 grasp.
      run.stopped = true;
      for (int l = level - 1; l >= 0; --l) grasp = ExtendGrasp(hierarchy, grasp, l);
      LevelObjective finest(hierarchy.level(0).contacts, params, &evaluator);
      run.final_grasp = MakeGraspReport(hierarchy, 0, grasp, finest.Evaluate(grasp));
      run.counters += finest.counters();
      run.seconds = SecondsSince(start);
      return run;
    }
  }
  run.final_grasp = run.levels.back().grasp;
  run.seconds = SecondsSince(start);
  return run;
}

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
  }
  return SolveMultilevelFrom(hierarchy, params, initial, options, on_level);
}

}  // namespace graspd
