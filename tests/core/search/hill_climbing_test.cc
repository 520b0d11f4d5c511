// Hill climbing (Alg. 2): monotone theta, the same answer as an exhaustive scan, and the
// neighbourhood rules of SPEC.md.
#include "core/search/hill_climbing.h"

#include <limits>

#include "core/search/initialization.h"
#include "core/search/seeded_random.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/search/search_test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::BundledHierarchy;

// Alg. 2 written the plain way: evaluate every grasp of the neighbourhood product that moves at
// most `moved` contacts (all of them: the paper's full product), move to the first strictly
// best. The production code enumerates moves by blocks and skips candidates by bounds; it must
// agree exactly.
GraspFaces ReferenceHillClimb(LevelObjective& objective, GraspFaces grasp, int moved) {
  const SolverParameters& p = objective.params();
  ObjectiveValue value = objective.Evaluate(grasp);
  for (int step = 0; step < p.max_steps_per_level; ++step) {
    const int eta = p.adaptive && !value.force_closed ? std::max(p.eta, 2) : p.eta;
    std::vector<std::vector<int32_t>> hoods;
    for (int32_t f : grasp) hoods.push_back(objective.surface().Neighbourhood(f, eta));
    GraspFaces best = grasp;
    ObjectiveValue best_value = value;
    std::vector<size_t> pos(grasp.size(), 0);
    while (true) {
      GraspFaces c;
      for (size_t i = 0; i < grasp.size(); ++i) c.push_back(hoods[i][pos[i]]);
      std::array<int32_t, kMaxContacts> sorted;
      int changed = 0;
      for (size_t i = 0; i < grasp.size(); ++i) changed += c[i] != grasp[i];
      if (c != grasp && changed <= moved && SortDistinct(c, &sorted)) {
        const ObjectiveValue v = objective.Evaluate(c);
        if (v.theta > best_value.theta) best_value = v, best = c;
      }
      int i = static_cast<int>(grasp.size()) - 1;
      while (i >= 0 && ++pos[i] == hoods[i].size()) pos[i--] = 0;
      if (i < 0) break;
    }
    if (best == grasp) break;
    grasp = best;
    value = best_value;
  }
  return grasp;
}

// (contacts, r, adaptive, max_moved_contacts); moved = contacts is the full product.
class HillClimbingTest : public ::testing::TestWithParam<std::tuple<int, double, bool, int>> {};

TEST_P(HillClimbingTest, MatchesExhaustiveScanAndThetaNeverDecreases) {
  const auto [contacts, r, adaptive, moved] = GetParam();
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  params.contacts = contacts;
  params.reach_bound = r;
  params.adaptive = adaptive;
  params.max_moved_contacts = moved;
  // A few hundred faces (the top level for m = 4, whose products are larger) keep the
  // exhaustive reference scan quick.
  const int level = h.num_levels() - (contacts >= 4 ? 1 : 2);
  const uint64_t seeds = contacts >= 4 ? 2 : 4;
  for (uint64_t seed = 1; seed <= seeds; ++seed) {
    SeededRandom random(seed);
    auto start = RandomGrasp(h.level(level).contacts, contacts, random);
    ASSERT_TRUE(start.ok());
    QualityEvaluator evaluator;
    LevelObjective objective(h.level(level).contacts, params, &evaluator);
    auto climb = HillClimb(objective, *start);
    ASSERT_TRUE(climb.ok()) << climb.status();
    EXPECT_FALSE(climb->stopped);
    EXPECT_EQ(climb->path.size(), static_cast<size_t>(climb->moves) + 1);
    EXPECT_EQ(climb->steps, climb->moves + 1);
    for (size_t i = 1; i < climb->path_theta.size(); ++i) {
      EXPECT_GT(climb->path_theta[i], climb->path_theta[i - 1]) << "seed " << seed;
    }
    QualityEvaluator reference_evaluator;
    LevelObjective reference_objective(h.level(level).contacts, params, &reference_evaluator);
    EXPECT_EQ(climb->grasp, ReferenceHillClimb(reference_objective, *start, moved))
        << "seed " << seed;
    EXPECT_LE(objective.counters().full_evaluations,
              reference_objective.counters().full_evaluations);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Settings, HillClimbingTest,
    ::testing::Values(std::make_tuple(3, 0.5, true, 3), std::make_tuple(3, 0.133, true, 3),
                      std::make_tuple(3, 0.5, false, 3), std::make_tuple(2, 0.3, true, 2),
                      std::make_tuple(4, 0.5, false, 4), std::make_tuple(3, 0.133, true, 1),
                      std::make_tuple(4, 0.5, false, 2), std::make_tuple(4, 0.3, false, 3),
                      std::make_tuple(5, 0.5, false, 2)));

TEST(HillClimbing, ConvergedGraspIsALocalMaximum) {
  const MeshHierarchy& h = BundledHierarchy("homer.obj");
  SolverParameters params;
  params.adaptive = false;
  const ContactSurface& surface = h.level(1).contacts;
  SeededRandom random(7);
  QualityEvaluator evaluator;
  LevelObjective objective(surface, params, &evaluator);
  auto climb = HillClimb(objective, *RandomGrasp(surface, 3, random));
  ASSERT_TRUE(climb.ok());
  // No single-contact move within N^1 improves theta.
  for (int i = 0; i < 3; ++i) {
    for (int32_t f : surface.Neighbourhood(climb->grasp[i], 1)) {
      GraspFaces c = climb->grasp;
      c[i] = f;
      std::array<int32_t, kMaxContacts> sorted;
      if (!SortDistinct(c, &sorted)) continue;
      EXPECT_LE(objective.Evaluate(c).theta, climb->value.theta);
    }
  }
}

TEST(HillClimbing, StopTokenStopsBeforeTheFirstScan) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  StopToken stop;
  stop.RequestStop();
  SeededRandom random(3);
  QualityEvaluator evaluator;
  LevelObjective objective(h.level(0).contacts, params, &evaluator);
  auto climb = HillClimb(objective, *RandomGrasp(h.level(0).contacts, 3, random), {.stop = &stop});
  ASSERT_TRUE(climb.ok());
  EXPECT_TRUE(climb->stopped);
  EXPECT_EQ(climb->steps, 0);
}

// An evaluation cap cuts a climb inside a scan, never after it: the climb stops before the
// evaluation that would pass the cap, and keeps the best grasp the cut scan has found (before,
// a scan cut short kept the grasp it started from, and the cap was only checked between scans,
// which let one wide scan run far past it).
TEST(HillClimbing, AnEvaluationCapIsNeverPassedAndACutScanKeepsWhatItFound) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  params.eta = 2;  // wide scans, so that a cap can fall inside one
  params.adaptive = false;
  SeededRandom random(5);
  const GraspFaces start = *RandomGrasp(h.level(0).contacts, 3, random);
  QualityEvaluator evaluator;
  struct Climbed {
    double theta;
    int64_t evaluations;
    bool stopped;
  };
  auto climb = [&](int64_t cap, int max_steps) {
    SolverParameters p = params;
    p.max_steps_per_level = max_steps;
    LevelObjective objective(h.level(0).contacts, p, &evaluator);
    absl::StatusOr<HillClimbResult> r = HillClimb(objective, start, {.max_full_evaluations = cap});
    EXPECT_TRUE(r.ok()) << r.status();
    return Climbed{r->value.theta, objective.counters().full_evaluations, r->stopped};
  };
  const int64_t uncapped = std::numeric_limits<int64_t>::max();
  const Climbed first_scan = climb(uncapped, 1);
  const Climbed whole = climb(uncapped, 1000);
  ASSERT_GT(first_scan.evaluations, 2);
  ASSERT_GT(whole.evaluations, first_scan.evaluations) << "the climb should take several scans";
  const double start_theta = climb(uncapped, 0).theta;
  ASSERT_GT(first_scan.theta, start_theta);

  // Cut just before the first scan's last evaluation: the scan's winner (a best-first scan
  // finds it early and spends the rest proving it) is kept.
  const Climbed cut = climb(first_scan.evaluations - 1, 1000);
  EXPECT_TRUE(cut.stopped);
  EXPECT_LE(cut.evaluations, first_scan.evaluations - 1);
  EXPECT_GT(cut.theta, start_theta);
  EXPECT_EQ(cut.theta, first_scan.theta);

  // Every cap holds exactly, and more evaluations never give a lower theta.
  double previous = start_theta;
  constexpr int kCaps = 10;
  for (int i = 0; i <= kCaps; ++i) {
    const int64_t cap = 2 + (whole.evaluations - 2) * i / kCaps;
    const Climbed c = climb(cap, 1000);
    EXPECT_LE(c.evaluations, cap) << "cap " << cap;
    EXPECT_GE(c.theta, previous) << "cap " << cap;
    EXPECT_LE(c.theta, whole.theta) << "cap " << cap;
    previous = c.theta;
  }
  const Climbed enough = climb(whole.evaluations, 1000);
  EXPECT_EQ(enough.theta, whole.theta);
  EXPECT_FALSE(enough.stopped);
}

TEST(HillClimbing, HugeNeighbourhoodProductIsRefused) {
  const MeshHierarchy& h = BundledHierarchy("spot.obj");
  SolverParameters params;
  params.contacts = 3;
  params.max_candidates_per_step = 100;  // N^2 of three faces is far larger
  SeededRandom random(3);
  QualityEvaluator evaluator;
  LevelObjective objective(h.level(0).contacts, params, &evaluator);
  auto climb = HillClimb(objective, *RandomGrasp(h.level(0).contacts, 3, random));
  // The parameters ask for too much work: INVALID_ARGUMENT (RESOURCE_EXHAUSTED is reserved for
  // server capacity, which a retry may find).
  EXPECT_EQ(climb.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(climb.status().message()),
              ::testing::HasSubstr("max_candidates_per_step"));
}

}  // namespace
}  // namespace graspd
