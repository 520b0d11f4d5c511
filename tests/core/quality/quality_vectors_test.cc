// The 300 reference grasps of tests/data/quality_vectors.json, from their own contacts and
// normals: Q, R and theta within the reference tolerance, force closure exactly.
#include <cmath>

#include "core/quality/contact_wrenches.h"
#include "core/quality/grasp_quality.h"
#include "core/quality/objective.h"
#include "core/quality/qhull_quality.h"
#include "gtest/gtest.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::LoadQualityVectors;
using ::graspd::testing::QualityVector;
using ::graspd::testing::WithinReferenceTolerance;

constexpr size_t kExpectedVectors = 300;

FrictionModel ModelOf(const QualityVector& v) {
  FrictionModel model;
  model.mu = v.mu;
  model.cone_edges = v.k;
  model.center_of_mass = v.com;
  model.torque_scale = v.rho;
  return model;
}

TEST(QualityVectors, FileIsComplete) {
  const std::vector<QualityVector> vectors = LoadQualityVectors();
  ASSERT_EQ(vectors.size(), kExpectedVectors);
  int closed = 0;
  for (const QualityVector& v : vectors) closed += v.force_closed;
  EXPECT_GT(closed, 0);
  EXPECT_LT(closed, static_cast<int>(vectors.size()));
}

TEST(QualityVectors, FastEvaluatorMatchesReference) {
  QualityEvaluator evaluator;
  int checked = 0;
  for (const QualityVector& v : LoadQualityVectors()) {
    SCOPED_TRACE("vector id " + std::to_string(v.id));
    const std::vector<Vec6> w = GraspWrenches(v.contacts, v.normals, ModelOf(v));
    ASSERT_EQ(w.size(), v.contacts.size() * static_cast<size_t>(v.k));
    const QualityResult q = evaluator.Evaluate(w);
    EXPECT_TRUE(WithinReferenceTolerance(q.q, v.q)) << q.q << " vs " << v.q;
    EXPECT_EQ(q.force_closed, v.force_closed);
    EXPECT_EQ(q.force_closed, q.q > 0);

    const double r = Reachability(v.contacts);
    EXPECT_TRUE(WithinReferenceTolerance(r, v.reachability)) << r << " vs " << v.reachability;
    const double theta = Objective(q.q, r, v.r, v.alpha);
    EXPECT_TRUE(WithinReferenceTolerance(theta, v.theta)) << theta << " vs " << v.theta;

    const GraspMetrics metrics =
        EvaluateGraspMetrics(v.contacts, v.normals, ModelOf(v), v.r, v.alpha);
    EXPECT_EQ(metrics.q, q.q);
    EXPECT_EQ(metrics.reachability, r);
    EXPECT_EQ(metrics.theta, theta);
    EXPECT_EQ(metrics.force_closed, q.force_closed);
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(kExpectedVectors));
  EXPECT_EQ(evaluator.stats().fallbacks, 0);
}

TEST(QualityVectors, QhullOracleMatchesReference) {
  for (const QualityVector& v : LoadQualityVectors()) {
    SCOPED_TRACE("vector id " + std::to_string(v.id));
    const QhullQualityResult q = QhullQuality(GraspWrenches(v.contacts, v.normals, ModelOf(v)));
    EXPECT_TRUE(WithinReferenceTolerance(q.q, v.q)) << q.q << " vs " << v.q;
    EXPECT_EQ(q.q > 0, v.force_closed);
    ASSERT_EQ(q.hull_margin.has_value(), v.hull_margin.has_value());
    if (v.hull_margin.has_value()) {
      EXPECT_TRUE(WithinReferenceTolerance(*q.hull_margin, *v.hull_margin))
          << *q.hull_margin << " vs " << *v.hull_margin;
    }
  }
}

TEST(QualityVectors, ReachabilityPenalty) {
  EXPECT_EQ(ReachabilityPenalty(0.3, 0.5, 4.0), 0.0);
  EXPECT_EQ(ReachabilityPenalty(0.5, 0.5, 4.0), 0.0);
  EXPECT_NEAR(ReachabilityPenalty(0.75, 0.5, 4.0), std::exp(1.0) - 1.0, 1e-15);
  EXPECT_NEAR(Objective(0.2, 0.75, 0.5, 4.0), 0.2 - (std::exp(1.0) - 1.0), 1e-15);
}

}  // namespace
}  // namespace graspd
