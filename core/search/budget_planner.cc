#include "core/search/budget_planner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <optional>

#include "absl/strings/str_cat.h"
#include "core/common/out_of_range.h"
#include "core/common/status_macros.h"
#include "core/search/coarse_search.h"
#include "core/search/initialization.h"
#include "core/search/seeded_random.h"

namespace graspd {
namespace {

using Clock = std::chrono::steady_clock;

// Runs one call may start, whatever its budget: 10^6 bunny runs take hours.
constexpr int kMaxBudgetRuns = 1'000'000;
// The share of the budget spent on runs before the best answer is polished.
constexpr double kRunsShare = 0.6;
// Polishing climbs level 0 with eta + 1 .. eta + kPolishOrders (at most 4).
constexpr int kPolishOrders = 2;
// Moves of one contact at a time over N^eta, eta = eta + 2 .. kPolishSingleTo: m * |N| grasps a
// step where the full product has |N|^m.
constexpr int kPolishSingleTo = 8;

// The coarse search goes below the top level while a level lists at most this many tuples per
// second of a time budget, and per exact evaluation of an evaluation budget: both keep it to
// about a quarter of the budget (measured on the bundled meshes at r = 0.133: ~1.2 million
// tuples a second, 4-8 % of them evaluated exactly).
constexpr double kFinerTuplesPerSecond = 300'000;
constexpr int64_t kFinerTuplesPerEvaluation = 3;

int64_t MaxFinerCoarseTuples(const PlanBudget& budget) {
  int64_t limit = kMaxCoarseTuples;
  if (budget.seconds > 0) {
    limit = std::min(limit, static_cast<int64_t>(budget.seconds * kFinerTuplesPerSecond));
  }
  if (budget.evaluations > 0) {
    limit = std::min(limit, budget.evaluations * kFinerTuplesPerEvaluation);
  }
  return limit;
}

// The level the random start of the run k places after the given start is drawn on (by run
// index, so an evaluation budget's answer does not depend on the workers): every other run on
// the level below the top, the others on the top and levels top - 2 .. 1 in turn (with three
// levels or fewer, all of them in turn). Runs from the top alone end in few distinct optima,
// since the descent from 100 faces is deterministic; a start drawn on a finer level reaches
// basins the top level has lost (on the fandisk at r = 0.5, random starts on the 336-face level
// found Q = 0.266 in 25 runs, where 100 from the top stay at 0.221), and its run climbs fewer
// levels. The level below the top gave the best answers at r = 0.5 on homer, the bunny and spot
// (bench/README.md, "Where the runs' answers come from"), and level 1 the worst at the highest
// cost, but at r = 0.133 homer's best-known came from level 1: so half the runs, not all. Under
// an evaluation budget of 25,000, seeds 0-19, against all levels in turn: homer's median Q
// 0.0655 -> 0.0657 (r = 0.133) and 0.2485 -> 0.2597 (r = 0.5), the other six settings the same.
// Level 0 is left out: a climb from a random grasp of the full mesh takes many small steps.
int RandomStartLevel(const MeshHierarchy& hierarchy, int k) {
  const int top = hierarchy.num_levels() - 1;
  if (top <= 2) return top == 0 ? 0 : top - k % top;
  if (k % 2 == 1) return top - 1;
  const int j = (k / 2) % (top - 1);  // top, top - 2, ..., 1
  return j == 0 ? top : top - 1 - j;
}

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct FinishedRun {
  RunResult run;
  InitMethod start;
};

// What the workers share, under `mu`.
struct BudgetState {
  std::mutex mu;
  std::map<int, FinishedRun> finished;  // by run index, not yet counted
  std::vector<FinishedRun> counted;     // counted runs, in the order they were counted
  int next_to_count = 0;                // evaluation budget: runs are counted in run order
  int64_t evaluations = 0;
  std::optional<size_t> best;                         // index into `counted`
  std::optional<std::pair<int, absl::Status>> error;  // the lowest failing run and its error

  void NoteError(int run, absl::Status status) {
    if (!error.has_value() || run < error->first) error.emplace(run, std::move(status));
  }
};

// Hill climbing on level 0 from `faces`, each climb from where the last ended: larger
// neighbourhoods than a run's escape its local optimum. First the full product with eta + 1,
// then moves of one contact at a time with eta + 2 .. kPolishSingleTo, which cost m * |N| grasps
// a step where the full product costs |N|^m, so they reach much farther (N^8 of a bunny face
// has ~250 faces), last the full product with eta + 2 (at most 4), the costliest: a scan of it
// took 82,000 exact evaluations and 1.8 s on homer at r = 0.133, so a time budget's deadline
// should cut it, not the cheap moves. After an improvement past the first climb, the sequence
// starts over (a variable neighbourhood descent). Under an evaluation budget of 25,000 (seeds
// 0-19) the bunny's median Q at r = 0.5 rose 0.2804 -> 0.2885 (18 seeds higher, none lower),
// and no other setting's median moved (bench/README.md). The answer is chosen as a run's is
// (ChooseFinalGrasp), so it is never worse than `faces`.
absl::StatusOr<RunResult> Polish(const MeshHierarchy& hierarchy, const SolverParameters& params,
                                 const GraspFaces& faces, int run_index, uint64_t seed,
                                 const StopToken* stop, int64_t max_evaluations) {
  const Clock::time_point start = Clock::now();
  RunResult run;
  run.run = run_index;
  run.seed = seed;
  run.start = InitMethod::kPolish;
  QualityEvaluator evaluator;
  GraspFaces grasp = faces;
  std::optional<GraspReport> best;
  // The neighbourhoods, in order: the full product with eta + 1, moves of one contact with
  // eta + 2 .. kPolishSingleTo, then the full products with eta + 2 .. eta + kPolishOrders
  // (the costliest: last, so that a time budget's deadline cuts them rather than the cheap
  // moves). After an improvement past the first, the first again.
  struct Hood {
    int eta;
    int moved;  // 0: the automatic schedule
  };
  std::vector<Hood> hoods;
  const int full_to = std::min(4, params.eta + kPolishOrders);
  if (params.eta + 1 <= full_to) hoods.push_back({params.eta + 1, 0});
  for (int eta = params.eta + 2; eta <= kPolishSingleTo; ++eta) hoods.push_back({eta, 1});
  for (int eta = params.eta + 2; eta <= full_to; ++eta) hoods.push_back({eta, 0});
  std::optional<double> theta;
  for (size_t h = 0; h < hoods.size();) {
    SolverParameters wider = params;
    wider.eta = hoods[h].eta;
    if (hoods[h].moved > 0) wider.max_moved_contacts = hoods[h].moved;
    LevelObjective objective(hierarchy.level(0).contacts, wider, &evaluator);
    const int64_t left = max_evaluations - run.counters.full_evaluations;
    if (left <= 0) break;
    ASSIGN_OR_RETURN(HillClimbResult climb,
                     HillClimb(objective, grasp, {.stop = stop, .max_full_evaluations = left}));
    run.counters += objective.counters();
    GraspReport answer = ChooseFinalGrasp(hierarchy, params, objective, climb.grasp, climb.value);
    if (!best.has_value() || BetterAnswer(answer, *best, params)) best = std::move(answer);
    const bool improved = theta.has_value() && climb.value.theta > *theta;
    theta = climb.value.theta;
    grasp = climb.grasp;
    const bool stopped = climb.stopped;
    run.levels.push_back(MakeLevelReport(hierarchy, params, run_index, 0, std::move(climb),
                                         objective.counters(), run.counters, SecondsSince(start)));
    if (stopped) {
      run.stopped = true;
      break;
    }
    h = improved && h > 0 ? 0 : h + 1;
  }
  if (!best.has_value()) {  // no evaluations left: the grasp as it came
    QualityEvaluator e;
    LevelObjective objective(hierarchy.level(0).contacts, params, &e);
    best = MakeGraspReport(hierarchy, 0, faces, objective.Evaluate(faces), params.reach_bound);
  }
  run.final_grasp = std::move(*best);
  run.seconds = SecondsSince(start);
  return run;
}

}  // namespace

absl::Status ValidatePlanBudget(const PlanBudget& budget) {
  if (!std::isfinite(budget.seconds) || budget.seconds < 0 || budget.seconds > 3600) {
    return OutOfRangeError("budget seconds", budget.seconds, "from 0 (no time limit) to 3600");
  }
  if (budget.evaluations < 0 || budget.evaluations > 1'000'000'000) {
    return OutOfRangeError("budget evaluations", budget.evaluations,
                           "from 0 (no evaluation limit) to 10^9");
  }
  return absl::OkStatus();
}

absl::Status CheckBudgetStarts(InitMethod init, int restarts) {
  if (init != InitMethod::kRandom && init != InitMethod::kGiven &&
      init != InitMethod::kCoarseBest) {
    return absl::InvalidArgumentError(
        "a budget chooses its own starts (the coarse search's, then random ones): leave the "
        "initialisation unset (or random or coarse), or given with initial faces for a first "
        "start");
  }
  if (restarts != 1) {
    return absl::InvalidArgumentError(
        "a budget chooses the number of runs: leave restarts unset (or 1)");
  }
  return absl::OkStatus();
}

absl::StatusOr<BudgetResult> PlanWithinBudget(const MeshHierarchy& hierarchy,
                                              const SolverParameters& params,
                                              const BudgetOptions& options, Executor& executor,
                                              const LevelCallback& on_level,
                                              const BestCallback& on_best) {
  const Clock::time_point start = Clock::now();
  RETURN_IF_ERROR(ValidateSolverParameters(params));  // once: the runs do not check again
  RETURN_IF_ERROR(ValidatePlanBudget(options.budget));
  if (!options.budget.active()) {
    return absl::InvalidArgumentError("a budget needs seconds or evaluations (or both) above 0");
  }
  const PlanBudget& budget = options.budget;
  std::optional<Clock::time_point> deadline;
  if (budget.seconds > 0) {
    deadline = start + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(budget.seconds));
  }
  const StopToken budget_stop(options.stop, deadline);
  const auto stopped_by_caller = [&] {
    return options.stop != nullptr && options.stop->StopRequested();
  };
  const int top = hierarchy.num_levels() - 1;
  const ContactSurface& top_surface = hierarchy.level(top).contacts;

  std::optional<GraspFaces> given_start;  // the caller's, run 0
  if (!options.initial_faces.empty()) {
    ASSIGN_OR_RETURN(given_start,
                     GivenInitialGrasp(hierarchy, params.contacts, options.initial_faces));
  }
  if (top_surface.num_usable() < params.contacts) {
    SeededRandom random(options.seed);
    return RandomGrasp(top_surface, params.contacts, random).status();  // FailedPrecondition
  }
  const int given = given_start.has_value() ? 1 : 0;
  // The run order: the given start, kCoarseStarts places for the coarse search's grasps, then
  // random starts. The coarse search runs on the first worker while the others start random
  // runs (on the fandisk at r = 0.5 it takes ~5,000 evaluations, a fifth of a second's budget,
  // where the other worker idled); its places are fixed, so an evaluation budget's answer does
  // not depend on when it ends. A place the search leaves empty (fewer grasps, too many
  // tuples, or the time ran out first) gets a random start.
  const int coarse_begin = given;
  const int coarse_end = given + kCoarseStarts;
  CoarseStartsResult coarse;  // written by the coarse task before coarse_done is set

  BudgetState state;
  const bool count_in_order = budget.evaluations > 0;
  bool coarse_done = false;        // under state.mu
  int next_coarse = coarse_begin;  // under state.mu: the next coarse place to claim
  int next_run = 0;                // under state.mu: the next other place, past the coarse ones
  int started = 0;                 // under state.mu: runs claimed in all
  // The next place in the run order a worker may take (under state.mu): the coarse places once
  // the search is done, before the others.
  auto claim = [&] {
    ++started;
    if (coarse_done && next_coarse < coarse_end) return next_coarse++;
    if (next_run >= coarse_begin && next_run < coarse_end) next_run = coarse_end;
    return next_run++;
  };
  // Claims start again at place `from` (an evaluation budget's next phase).
  auto claim_from = [&](int from) {
    next_coarse = std::clamp(from, coarse_begin, coarse_end);
    next_run = from < coarse_begin ? from : std::max(from, coarse_end);
  };
  auto coarse_search = [&] {
    absl::StatusOr<CoarseStartsResult> found = CoarseStarts(
        hierarchy, params, options.seed, kCoarseStarts, &budget_stop, MaxFinerCoarseTuples(budget));
    std::lock_guard<std::mutex> lock(state.mu);
    // Otherwise too many tuples, or the time budget (or the caller) stopped it first.
    if (found.ok()) coarse = std::move(*found);
    // Counted now under a time budget; under an evaluation budget in its place in the run
    // order, when the run of its first place is counted.
    if (!count_in_order) state.evaluations += coarse.counters.full_evaluations;
    coarse_done = true;
  };

  // Counts one finished run (under state.mu): reports its levels, then a new best. Levels are
  // reported only now, so a run that is not counted (past an evaluation budget) is never seen.
  auto count = [&](FinishedRun finished) {
    if (count_in_order && finished.run.run == coarse_begin) {
      state.evaluations += coarse.counters.full_evaluations;
    }
    if (on_level) {
      for (const LevelReport& level : finished.run.levels) on_level(level);
    }
    state.evaluations += finished.run.counters.full_evaluations;
    state.counted.push_back(std::move(finished));
    const size_t index = state.counted.size() - 1;
    if (!state.best.has_value() ||
        BetterAnswer(state.counted[index].run.final_grasp,
                     state.counted[*state.best].run.final_grasp, params)) {
      state.best = index;
      if (on_best) {
        const FinishedRun& b = state.counted[index];
        on_best(BestUpdate{b.run.run, b.start, b.run.final_grasp, SecondsSince(start),
                           state.evaluations});
      }
    }
  };
  // Whether the current phase's evaluations are spent (under state.mu).
  int64_t phase_evaluations = 0;
  auto spent = [&] { return count_in_order && state.evaluations >= phase_evaluations; };
  auto count_ready_in_order = [&] {
    while (!spent() || state.counted.empty()) {  // run 0 is always counted
      auto it = state.finished.find(state.next_to_count);
      if (it == state.finished.end()) break;
      FinishedRun run = std::move(it->second);
      state.finished.erase(it);
      ++state.next_to_count;
      count(std::move(run));
    }
  };

  int discarded = 0;
  // Multilevel runs on every worker until `phase_stop` fires or phase_evaluations are counted;
  // the first worker does `first_task` (if any) before its runs.
  auto run_phase = [&](const StopToken& phase_stop, std::function<void()> first_task) {
    auto worker = [&] {
      while (true) {
        int i = 0;
        {
          std::lock_guard<std::mutex> lock(state.mu);
          if (state.error.has_value()) return;
          // The first run always starts, so a budget ends with an answer however small it is.
          if (started > 0 && (spent() || started >= kMaxBudgetRuns || phase_stop.StopRequested())) {
            return;
          }
          i = claim();
        }
        GraspFaces initial;
        InitMethod kind = InitMethod::kRandom;
        uint64_t seed = RestartSeed(options.seed, i);
        int start_level = top;
        const int slot = i - coarse_begin;  // claimed only once the search is done
        if (i < given) {
          initial = *given_start;
          kind = InitMethod::kGiven;
          seed = options.seed;
        } else if (i < coarse_end && slot < static_cast<int>(coarse.grasps.size())) {
          initial = coarse.grasps[slot];
          kind = InitMethod::kCoarseBest;
          start_level = coarse.level;
          seed = options.seed;
        } else {
          start_level = RandomStartLevel(hierarchy, i - given);
          SeededRandom random(seed);
          absl::StatusOr<GraspFaces> g =
              RandomGrasp(hierarchy.level(start_level).contacts, params.contacts, random);
          if (g.ok()) {
            initial = std::move(*g);
          } else {  // too few usable faces there: the top level has enough (checked above)
            start_level = top;
            SeededRandom again(seed);
            initial = RandomGrasp(top_surface, params.contacts, again).value();
          }
        }
        SolveOptions solve;
        solve.init = kind;
        solve.seed = seed;
        solve.run = i;
        solve.start_level = start_level;
        // The whole budget's stop (a run is not cut by its phase's end), but run 0 and the
        // first random run (whichever starts first when the coarse search is slow) only stop
        // for the caller: however small the budget, the answer is a complete run's.
        const bool complete = i == 0 || (given == 0 && i == coarse_end);
        solve.stop = complete ? options.stop : &budget_stop;
        absl::StatusOr<RunResult> run =
            internal::SolveMultilevelFromValidated(hierarchy, params, initial, solve);
        std::lock_guard<std::mutex> lock(state.mu);
        if (!run.ok()) {
          state.NoteError(i, run.status());
          return;
        }
        if (count_in_order) {
          state.finished.emplace(i, FinishedRun{std::move(*run), kind});
          count_ready_in_order();
        } else {
          count(FinishedRun{std::move(*run), kind});
        }
      }
    };
    std::vector<std::function<void()>> tasks(std::max(1, options.workers), worker);
    if (first_task) {
      tasks[0] = [&] {
        first_task();
        worker();
      };
    }
    executor.RunAll(std::move(tasks));
  };

  // Phase 1: runs for kRunsShare of the budget.
  std::optional<Clock::time_point> runs_deadline;
  if (deadline.has_value()) {
    runs_deadline = start + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(budget.seconds * kRunsShare));
  }
  phase_evaluations = static_cast<int64_t>(static_cast<double>(budget.evaluations) * kRunsShare);
  run_phase(StopToken(&budget_stop, runs_deadline), coarse_search);
  if (stopped_by_caller()) return absl::CancelledError("the plan was stopped");
  if (state.error.has_value()) return state.error->second;

  // Phases 2 and 3: one worker polishes the best answer on level 0 while the others go on with
  // runs, then it joins them. Reproducible under an evaluation budget: the polish checks its cap
  // between scans, and runs that finished past phase 1's share were started only because
  // several workers ran at once: they are dropped, and the run order goes on from the counted
  // prefix, so the polish's place in it does not depend on the workers.
  phase_evaluations = budget.evaluations;
  if (count_in_order) {
    discarded += static_cast<int>(state.finished.size());
    state.finished.clear();
    claim_from(state.next_to_count);
  }
  std::function<void()> polish;
  if (!budget_stop.StopRequested() && !spent() && state.best.has_value()) {
    const int64_t cap = count_in_order ? budget.evaluations - state.evaluations
                                       : std::numeric_limits<int64_t>::max();
    const GraspFaces from = state.counted[*state.best].run.final_grasp.faces;
    const int index = claim();
    polish = [&, cap, from, index] {
      absl::StatusOr<RunResult> polished =
          Polish(hierarchy, params, from, index, options.seed, &budget_stop, cap);
      std::lock_guard<std::mutex> lock(state.mu);
      if (!polished.ok()) {
        state.NoteError(index, polished.status());
        return;
      }
      if (count_in_order) {
        // Counted in its place in the run order, after every run claimed before it.
        state.finished.emplace(index, FinishedRun{std::move(*polished), InitMethod::kPolish});
        count_ready_in_order();
      } else {
        count(FinishedRun{std::move(*polished), InitMethod::kPolish});
      }
    };
  }
  run_phase(budget_stop, std::move(polish));
  if (stopped_by_caller()) return absl::CancelledError("the plan was stopped");
  if (state.error.has_value()) return state.error->second;
  // A time budget can end an evaluation budget's run order with gaps filled only now.
  count_ready_in_order();

  BudgetResult result;
  result.discarded_runs = discarded + static_cast<int>(state.finished.size());
  result.evaluations = state.evaluations;
  result.coarse_evaluations = coarse.counters.full_evaluations;
  // Run order for the caller; best() is the last best reported.
  const int best_run = state.counted[*state.best].run.run;
  std::sort(state.counted.begin(), state.counted.end(),
            [](const FinishedRun& a, const FinishedRun& b) { return a.run.run < b.run.run; });
  for (FinishedRun& f : state.counted) {
    if (f.run.run == best_run) result.runs.best_run = static_cast<int>(result.runs.runs.size());
    result.runs.runs.push_back(std::move(f.run));
  }
  result.seconds = SecondsSince(start);
  return result;
}

}  // namespace graspd
