// CertifyOptimalityBound against exhaustive enumeration of every m-tuple on small surfaces
// (coarse levels of the bundled meshes as "level 0"), its budget monotonicity and determinism,
// and, on the real level 0 of every bundled mesh, against the best-known Q.
#include "core/certificate/optimality_bound.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "core/quality/contact_wrenches.h"
#include "core/quality/grasp_quality.h"
#include "core/quality/objective.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "tests/core/search/search_test_support.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::BundledHierarchy;
using ::graspd::testing::ReadFileOrDie;
using ::graspd::testing::TestDataPath;

// The best Q of any reachable m-set of distinct usable faces, each scored in ascending face
// order (as the planner and the bound score them).
double ExhaustiveOptimum(const ContactSurface& surface, const SolverParameters& params) {
  std::vector<int32_t> usable;
  for (int32_t f = 0; f < surface.num_faces(); ++f) {
    if (surface.usable(f)) usable.push_back(f);
  }
  const int m = params.contacts;
  const int n = static_cast<int>(usable.size());
  QualityEvaluator evaluator;
  std::vector<int> index(m);
  for (int i = 0; i < m; ++i) index[i] = i;
  double best = 0.0;
  std::vector<Vec3> contacts(m), normals(m);
  while (true) {
    for (int i = 0; i < m; ++i) {
      contacts[i] = surface.midpoint(usable[index[i]]);
      normals[i] = surface.inward_normal(usable[index[i]]);
    }
    if (IsReachable(Reachability(contacts), params)) {
      best =
          std::max(best, evaluator.Evaluate(GraspWrenches(contacts, normals, params.friction)).q);
    }
    int i = m - 1;
    while (i >= 0 && index[i] == n - m + i) --i;
    if (i < 0) break;
    ++index[i];
    for (int k = i + 1; k < m; ++k) index[k] = index[k - 1] + 1;
  }
  return best;
}

struct SmallCase {
  std::string mesh;
  int level;
  int contacts;
  bool soft;
  double r;
};

// Readable test names in ctest (instead of the parameter's bytes).
void PrintTo(const SmallCase& c, std::ostream* os) {
  *os << c.mesh << " level " << c.level << " m " << c.contacts << (c.soft ? " soft" : " point")
      << " r " << c.r;
}

SolverParameters CaseParameters(const SmallCase& c) {
  SolverParameters params;
  params.contacts = c.contacts;
  params.reach_bound = c.r;
  if (c.soft) {
    params.friction.contact_model = ContactModel::kSoftFinger;
    params.friction.torsional_friction = 0.05;
  }
  return params;
}

std::vector<SmallCase> SmallCases() {
  std::vector<SmallCase> cases;
  for (const std::string mesh : {"spot.obj", "fandisk.obj", "homer.obj", "stanford-bunny.obj"}) {
    for (double r : {0.133, 0.5}) {
      cases.push_back({mesh, 3, 2, true, r});  // two soft fingers, a few hundred faces
      // Three point contacts: ~100 faces (every triple), and at the small r, where few triples
      // are reachable, a few hundred.
      cases.push_back({mesh, r < 0.2 ? 3 : 4, 3, false, r});
    }
  }
  return cases;
}

class SmallSurface : public ::testing::TestWithParam<SmallCase> {};

TEST_P(SmallSurface, ClosesOnTheExhaustiveOptimumAndNeverGoesBelowIt) {
  const SmallCase& c = GetParam();
  const ContactSurface& surface = BundledHierarchy(c.mesh).level(c.level).contacts;
  const SolverParameters params = CaseParameters(c);
  const auto t0 = std::chrono::steady_clock::now();
  const double optimum = ExhaustiveOptimum(surface, params);
  const double exhaustive_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(optimum, 0.0);
  // Stopped early at several node budgets: looser, never below the optimum.
  for (int64_t nodes : {1, 10, 100, 1000}) {
    BoundOptions options{.max_seconds = 0, .max_nodes = nodes};
    absl::StatusOr<BoundResult> bound = CertifyOptimalityBound(surface, params, options);
    ASSERT_TRUE(bound.ok()) << bound.status();
    EXPECT_GE(bound->upper_bound, optimum) << nodes << " nodes";
    EXPECT_LE(bound->best_q, optimum);
  }
  BoundOptions unlimited{.max_seconds = 0};
  absl::StatusOr<BoundResult> bound = CertifyOptimalityBound(surface, params, unlimited);
  ASSERT_TRUE(bound.ok()) << bound.status();
  EXPECT_TRUE(bound->exact);
  EXPECT_GE(bound->upper_bound, optimum);
  EXPECT_NEAR(bound->upper_bound, optimum, 1e-12);
  EXPECT_EQ(bound->best_q, optimum);
  ASSERT_EQ(static_cast<int>(bound->best_faces.size()), c.contacts);
  EXPECT_TRUE(std::is_sorted(bound->best_faces.begin(), bound->best_faces.end()));
  std::printf("%d faces, optimum %.4f: exhaustive %.2f s, bound %.2f s (%lld nodes, %lld evals)\n",
              surface.num_usable(), optimum, exhaustive_seconds, bound->seconds,
              static_cast<long long>(bound->nodes), static_cast<long long>(bound->evaluations));
}

INSTANTIATE_TEST_SUITE_P(BundledMeshes, SmallSurface, ::testing::ValuesIn(SmallCases()),
                         [](const ::testing::TestParamInfo<SmallCase>& info) {
                           const SmallCase& c = info.param;
                           std::string name =
                               c.mesh.substr(0, c.mesh.find_first_of(".-")) + "_level" +
                               std::to_string(c.level) + "_m" + std::to_string(c.contacts) +
                               (c.soft ? "_soft" : "_point") + (c.r < 0.2 ? "_r0133" : "_r05");
                           return name;
                         });

TEST(CertifyOptimalityBound, AKnownQPrunesWithoutChangingTheAnswer) {
  const SmallCase c{"spot.obj", 3, 2, true, 0.5};
  const ContactSurface& surface = BundledHierarchy(c.mesh).level(c.level).contacts;
  const SolverParameters params = CaseParameters(c);
  const double optimum = ExhaustiveOptimum(surface, params);
  absl::StatusOr<BoundResult> plain =
      CertifyOptimalityBound(surface, params, BoundOptions{.max_seconds = 0});
  absl::StatusOr<BoundResult> seeded = CertifyOptimalityBound(
      surface, params, BoundOptions{.max_seconds = 0, .known_q = 0.9 * optimum});
  ASSERT_TRUE(plain.ok() && seeded.ok());
  EXPECT_TRUE(seeded->exact);
  EXPECT_EQ(seeded->upper_bound, optimum);
  EXPECT_LE(seeded->nodes, plain->nodes);
}

TEST(CertifyOptimalityBound, ALargerNodeBudgetNeverLoosensTheBoundAndRunsRepeat) {
  for (const bool soft : {false, true}) {
    const ContactSurface& surface = BundledHierarchy("fandisk.obj").level(1).contacts;
    SolverParameters params = CaseParameters({"fandisk.obj", 1, soft ? 2 : 3, soft, 0.133});
    double previous = 1e300;
    std::vector<double> bounds;
    for (int64_t nodes : {10, 100, 1000, 5000}) {
      BoundOptions options{.max_seconds = 0, .max_nodes = nodes};
      absl::StatusOr<BoundResult> bound = CertifyOptimalityBound(surface, params, options);
      ASSERT_TRUE(bound.ok());
      EXPECT_LE(bound->upper_bound, previous) << nodes << " nodes";
      EXPECT_GE(bound->upper_bound, bound->best_q);
      previous = bound->upper_bound;
      bounds.push_back(bound->upper_bound);
      absl::StatusOr<BoundResult> again = CertifyOptimalityBound(surface, params, options);
      ASSERT_TRUE(again.ok());
      EXPECT_EQ(again->upper_bound, bound->upper_bound);
      EXPECT_EQ(again->best_faces, bound->best_faces);
      EXPECT_EQ(again->evaluations, bound->evaluations);
    }
    EXPECT_LT(bounds.back(), bounds.front());  // the budget buys something
  }
}

TEST(CertifyOptimalityBound, ProgressOnlyTightensAndEndsOnTheResult) {
  const ContactSurface& surface = BundledHierarchy("spot.obj").level(1).contacts;
  SolverParameters params;
  params.reach_bound = 0.133;
  std::vector<BoundProgress> seen;
  BoundOptions options{.max_seconds = 0,
                       .max_nodes = 2000,
                       .on_progress = [&](const BoundProgress& p) { seen.push_back(p); }};
  absl::StatusOr<BoundResult> bound = CertifyOptimalityBound(surface, params, options);
  ASSERT_TRUE(bound.ok());
  ASSERT_GE(seen.size(), 2u);
  for (size_t i = 1; i < seen.size(); ++i) {
    EXPECT_LE(seen[i].upper_bound, seen[i - 1].upper_bound);
    EXPECT_GE(seen[i].incumbent, seen[i - 1].incumbent);
    EXPECT_GE(seen[i].upper_bound, seen[i].incumbent);
  }
  EXPECT_EQ(seen.back().upper_bound, bound->upper_bound);
  EXPECT_EQ(seen.back().nodes, bound->nodes);
}

TEST(CertifyOptimalityBound, AStopTokenEndsTheSearchWithASoundBound) {
  const ContactSurface& surface = BundledHierarchy("spot.obj").level(0).contacts;
  SolverParameters params;
  StopToken stop;
  stop.RequestStop();
  absl::StatusOr<BoundResult> bound =
      CertifyOptimalityBound(surface, params, BoundOptions{.max_seconds = 0, .stop = &stop});
  ASSERT_TRUE(bound.ok());
  EXPECT_EQ(bound->nodes, 0);
  EXPECT_FALSE(bound->exact);
  EXPECT_GT(bound->upper_bound, 0.0);
}

TEST(CertifyOptimalityBound, RejectsBadOptions) {
  const ContactSurface& surface = BundledHierarchy("spot.obj").level(4).contacts;
  SolverParameters params;
  EXPECT_FALSE(CertifyOptimalityBound(surface, params, {.max_nodes = -1}).ok());
  EXPECT_FALSE(CertifyOptimalityBound(surface, params, {.known_q = -1}).ok());
  params.contacts = 1;
  EXPECT_FALSE(CertifyOptimalityBound(surface, params, {}).ok());
}

TEST(OptimalityGap, IsTheRelativeDistanceToTheBound) {
  EXPECT_EQ(OptimalityGap(0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(OptimalityGap(0.4, 0.3), 0.25);
  EXPECT_EQ(OptimalityGap(0.3, 0.3), 0.0);
}

// On the input meshes themselves, 1 s each: never below the best Q anyone has found.
TEST(CertifyOptimalityBound, NeverBelowTheBestKnownQOfABundledMesh) {
  const nlohmann::json doc = nlohmann::json::parse(ReadFileOrDie(TestDataPath("best_known.json")));
  int checked = 0;
  for (const nlohmann::json& e : doc["entries"]) {
    const std::string mesh = e["mesh"].get<std::string>();
    SolverParameters params;
    params.reach_bound = e["r"].get<double>();
    params.contacts = e["contacts"].get<int>();
    params.friction.mu = e["mu"].get<double>();
    params.friction.cone_edges = e["cone_edges"].get<int>();
    const double best_known = e["q"].get<double>();
    const ContactSurface& surface = BundledHierarchy(mesh).level(0).contacts;
    absl::StatusOr<BoundResult> bound =
        CertifyOptimalityBound(surface, params, BoundOptions{.max_seconds = 1});
    ASSERT_TRUE(bound.ok()) << bound.status();
    EXPECT_GE(bound->upper_bound, best_known) << mesh << " at r = " << params.reach_bound;
    EXPECT_GE(bound->upper_bound, bound->best_q);
    std::printf("%s r=%.3f: bound %.4f, best known %.4f (gap %.0f %%), own best %.4f, %lld nodes\n",
                mesh.c_str(), params.reach_bound, bound->upper_bound, best_known,
                100 * OptimalityGap(bound->upper_bound, best_known), bound->best_q,
                static_cast<long long>(bound->nodes));
    ++checked;
  }
  EXPECT_EQ(checked, 8);
}

}  // namespace
}  // namespace graspd
