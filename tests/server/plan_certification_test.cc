// Certifying a planned answer without a server: the budget's defaults and ranges, the throttle,
// soundness against the planner's answer, the streamed updates, and the certificate's grasp
// replacing a worse answer.
#include "server/plan_certification.h"

#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "core/quality/objective.h"
#include "core/search/multilevel_solver.h"
#include "gtest/gtest.h"
#include "tests/core/search/search_test_support.h"

namespace graspd::server {
namespace {

using ::graspd::testing::BundledHierarchy;

SolverParameters TwoSoftFingers(double r) {
  SolverParameters params;
  params.contacts = 2;
  params.reach_bound = r;
  params.friction.contact_model = ContactModel::kSoftFinger;
  return params;
}

GraspReport PlannedAnswer(const MeshHierarchy& hierarchy, const SolverParameters& params,
                          uint64_t seed) {
  absl::StatusOr<RunResult> run = SolveMultilevel(hierarchy, params, {.seed = seed});
  EXPECT_TRUE(run.ok()) << run.status();
  return run.ok() ? run->final_grasp : GraspReport{};
}

TEST(CertifyBudgetTest, NothingGivenIsOneSecondAndValuesOutOfRangeNameTheirField) {
  absl::StatusOr<CertifyBudget> defaults = MakeCertifyBudget(0, 0);
  ASSERT_TRUE(defaults.ok());
  EXPECT_EQ(defaults->seconds, kDefaultCertifySeconds);
  EXPECT_EQ(defaults->nodes, 0);
  absl::StatusOr<CertifyBudget> nodes_only = MakeCertifyBudget(0, 2000);
  ASSERT_TRUE(nodes_only.ok());
  EXPECT_EQ(nodes_only->seconds, 0);  // a node budget alone is reproducible
  EXPECT_EQ(nodes_only->nodes, 2000);
  for (double seconds : {-1.0, 600.5, std::nan("")}) {
    absl::StatusOr<CertifyBudget> bad = MakeCertifyBudget(seconds, 0);
    ASSERT_FALSE(bad.ok()) << seconds;
    EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_TRUE(absl::StrContains(bad.status().message(), "certify.seconds")) << bad.status();
    EXPECT_TRUE(absl::StrContains(bad.status().message(), "600")) << bad.status();
  }
  for (int64_t nodes : {int64_t{-1}, kMaxCertifyNodes + 1}) {
    absl::StatusOr<CertifyBudget> bad = MakeCertifyBudget(1, nodes);
    ASSERT_FALSE(bad.ok()) << nodes;
    EXPECT_TRUE(absl::StrContains(bad.status().message(), "certify.nodes")) << bad.status();
  }
  EXPECT_TRUE(absl::StrContains(MakeCertifyBudget(-1, 0, "--certify-").status().message(),
                                "--certify-seconds"));
}

TEST(ProgressThrottleTest, TheFirstUpdatePassesThenAtMostOnePerInterval) {
  ProgressThrottle throttle(0.1);
  EXPECT_TRUE(throttle.Admit(0.0));
  EXPECT_FALSE(throttle.Admit(0.05));
  EXPECT_FALSE(throttle.Admit(0.099));
  EXPECT_TRUE(throttle.Admit(0.1));
  EXPECT_FALSE(throttle.Admit(0.15));
  EXPECT_TRUE(throttle.Admit(0.5));
}

TEST(CertifyPlannedAnswerTest, TheBoundHoldsForTheAnswerAndUpdatesOnlyTighten) {
  const MeshHierarchy& hierarchy = BundledHierarchy("spot.obj");
  const SolverParameters params = TwoSoftFingers(0.133);
  const GraspReport answer = PlannedAnswer(hierarchy, params, 1);
  ASSERT_TRUE(answer.reachable);
  std::vector<CertifyProgress> updates;
  absl::StatusOr<PlanCertification> c =
      CertifyPlannedAnswer(hierarchy, params, answer, {.nodes = 2000}, nullptr,
                           [&](const CertifyProgress& p) { updates.push_back(p); });
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_GE(c->upper_bound, c->best.q);
  EXPECT_GE(c->best.q, answer.q);  // never worse than the answer
  EXPECT_GE(c->gap, 0.0);
  EXPECT_LE(c->gap, 1.0);
  EXPECT_DOUBLE_EQ(c->gap, OptimalityGap(c->upper_bound, c->best.q));
  EXPECT_LE(c->nodes, 2000);
  EXPECT_GT(c->evaluations, 0);
  ASSERT_FALSE(updates.empty());
  for (size_t i = 1; i < updates.size(); ++i) {
    EXPECT_LE(updates[i].upper_bound, updates[i - 1].upper_bound) << i;
    EXPECT_GE(updates[i].seconds, updates[i - 1].seconds) << i;
  }
  EXPECT_EQ(updates.back().upper_bound, c->upper_bound);
  EXPECT_EQ(updates.back().nodes, c->nodes);
  EXPECT_EQ(updates.back().gap, c->gap);
  if (c->from_certificate) {
    EXPECT_GT(c->best.q, answer.q);
    EXPECT_TRUE(c->best.reachable);
    EXPECT_EQ(c->best.level, 0);
    ASSERT_EQ(c->best.faces.size(), 2u);
    ASSERT_EQ(c->best.contacts_O.size(), 2u);
    ASSERT_EQ(c->best.normals.size(), 2u);
  } else {
    EXPECT_EQ(c->best.faces, answer.faces);
  }
}

TEST(CertifyPlannedAnswerTest, ABiggerNodeBudgetNeverGivesALooserBound) {
  const MeshHierarchy& hierarchy = BundledHierarchy("fandisk.obj");
  SolverParameters params;
  params.reach_bound = 0.133;
  const GraspReport answer = PlannedAnswer(hierarchy, params, 1);
  double previous = 0.0;
  for (int64_t nodes : {200, 1000, 4000}) {
    absl::StatusOr<PlanCertification> c =
        CertifyPlannedAnswer(hierarchy, params, answer, {.nodes = nodes});
    ASSERT_TRUE(c.ok()) << c.status();
    if (previous > 0) {
      EXPECT_LE(c->upper_bound, previous) << nodes;
    }
    previous = c->upper_bound;
    // Deterministic under a node budget alone.
    absl::StatusOr<PlanCertification> again =
        CertifyPlannedAnswer(hierarchy, params, answer, {.nodes = nodes});
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again->upper_bound, c->upper_bound);
    EXPECT_EQ(again->best.faces, c->best.faces);
  }
}

TEST(CertifyPlannedAnswerTest, TwoSoftFingersOnSpotAtSmallReachCloseOnTheOptimum) {
  const MeshHierarchy& hierarchy = BundledHierarchy("spot.obj");
  const SolverParameters params = TwoSoftFingers(0.133);
  const GraspReport answer = PlannedAnswer(hierarchy, params, 1);
  absl::StatusOr<PlanCertification> c =
      CertifyPlannedAnswer(hierarchy, params, answer, {.seconds = 120});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_TRUE(c->exact);
  // Exact: the answer (the planner's or the certificate's) is the optimum.
  EXPECT_NEAR(c->upper_bound, c->best.q, 1e-12);
  EXPECT_NEAR(c->gap, 0.0, 1e-9);
}

TEST(CertifyPlannedAnswerTest, AnUnreachableAnswerIsReplacedByTheCertificatesReachableGrasp) {
  const MeshHierarchy& hierarchy = BundledHierarchy("spot.obj");
  const SolverParameters params = TwoSoftFingers(0.133);
  GraspReport planned = PlannedAnswer(hierarchy, params, 1);
  // The same faces claimed unreachable (as a strict plan's answer is when no run found one):
  // its Q must not seed the search, and any reachable grasp beats it.
  GraspReport unreachable = planned;
  unreachable.reachable = false;
  unreachable.reachability = 1.0;
  unreachable.theta = -1.0;
  absl::StatusOr<PlanCertification> c =
      CertifyPlannedAnswer(hierarchy, params, unreachable, {.seconds = 120});
  ASSERT_TRUE(c.ok()) << c.status();
  // The search closes here (see above), so it evaluates the optimum itself.
  ASSERT_TRUE(c->exact);
  ASSERT_TRUE(c->from_certificate);
  EXPECT_TRUE(c->best.reachable);
  EXPECT_GE(c->best.q, planned.q);
  EXPECT_GT(c->best.q, 0.0);
  EXPECT_GE(c->upper_bound, c->best.q);
  // The grasp is scored as EvaluateGrasp scores it.
  const GraspMetrics metrics = EvaluateGraspMetrics(
      c->best.contacts_N, c->best.normals, params.friction, params.reach_bound, params.alpha);
  EXPECT_EQ(metrics.q, c->best.q);
  EXPECT_EQ(metrics.reachability, c->best.reachability);
}

TEST(CertifyPlannedAnswerTest, AFiredStopTokenEndsTheSearchEarlyWithASoundBound) {
  const MeshHierarchy& hierarchy = BundledHierarchy("spot.obj");
  SolverParameters params;
  params.reach_bound = 0.5;
  const GraspReport answer = PlannedAnswer(hierarchy, params, 1);
  StopToken stop;
  stop.RequestStop();
  absl::StatusOr<PlanCertification> c =
      CertifyPlannedAnswer(hierarchy, params, answer, {.seconds = 600}, &stop);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_FALSE(c->exact);
  EXPECT_LT(c->seconds, 5.0);
  EXPECT_GE(c->upper_bound, answer.q);
}

TEST(CertifyPlannedAnswerTest, OnlyALevelZeroAnswerCanBeCertified) {
  const MeshHierarchy& hierarchy = BundledHierarchy("spot.obj");
  GraspReport coarse;
  coarse.level = 1;
  absl::StatusOr<PlanCertification> c =
      CertifyPlannedAnswer(hierarchy, SolverParameters{}, coarse, {.nodes = 10});
  EXPECT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace graspd::server
