// The reference grasps of tests/data/quality_vectors.json (300, point contacts) and
// soft_finger_vectors.json (205, soft fingers, half of them m = 2), from their own contacts and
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

struct VectorFile {
  const char* name;     // in tests/data
  size_t vectors;       // records it holds
  bool soft_fingers;    // every record is a soft-finger one
  size_t two_contacts;  // records with m = 2
};

constexpr VectorFile kPointVectors{"quality_vectors.json", 300, false, 0};
constexpr VectorFile kSoftFingerVectors{"soft_finger_vectors.json", 205, true, 105};

FrictionModel ModelOf(const QualityVector& v) {
  FrictionModel model;
  model.mu = v.mu;
  model.cone_edges = v.k;
  model.center_of_mass = v.com;
  model.torque_scale = v.rho;
  if (v.soft_finger) {
    model.contact_model = ContactModel::kSoftFinger;
    model.torsional_friction = v.gamma;
  }
  return model;
}

class QualityVectors : public ::testing::TestWithParam<VectorFile> {};

TEST_P(QualityVectors, FileIsComplete) {
  const std::vector<QualityVector> vectors = LoadQualityVectors(GetParam().name);
  ASSERT_EQ(vectors.size(), GetParam().vectors);
  int closed = 0;
  size_t soft = 0;
  size_t two = 0;
  for (const QualityVector& v : vectors) {
    closed += v.force_closed;
    soft += v.soft_finger && v.gamma > 0;
    two += v.contacts.size() == 2;
  }
  EXPECT_GT(closed, 0);
  EXPECT_LT(closed, static_cast<int>(vectors.size()));
  EXPECT_EQ(soft, GetParam().soft_fingers ? vectors.size() : 0);
  EXPECT_EQ(two, GetParam().two_contacts);
}

TEST_P(QualityVectors, FastEvaluatorMatchesReference) {
  QualityEvaluator evaluator;
  size_t checked = 0;
  for (const QualityVector& v : LoadQualityVectors(GetParam().name)) {
    SCOPED_TRACE("vector id " + std::to_string(v.id));
    const std::vector<Vec6> w = GraspWrenches(v.contacts, v.normals, ModelOf(v));
    ASSERT_EQ(w.size(), v.contacts.size() * static_cast<size_t>(v.k + (v.soft_finger ? 2 : 0)));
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
  EXPECT_EQ(checked, GetParam().vectors);
  EXPECT_EQ(evaluator.stats().fallbacks, 0);
}

TEST_P(QualityVectors, QhullOracleMatchesReference) {
  for (const QualityVector& v : LoadQualityVectors(GetParam().name)) {
    SCOPED_TRACE("vector id " + std::to_string(v.id));
    const QhullQualityResult q = QhullQuality(GraspWrenches(v.contacts, v.normals, ModelOf(v)));
    EXPECT_TRUE(WithinReferenceTolerance(q.q, v.q)) << q.q << " vs " << v.q;
    EXPECT_EQ(q.q > 0, v.force_closed);
    // The soft-finger file records no hull margins.
    if (!GetParam().soft_fingers) {
      ASSERT_EQ(q.hull_margin.has_value(), v.hull_margin.has_value());
    }
    if (v.hull_margin.has_value()) {
      EXPECT_TRUE(WithinReferenceTolerance(*q.hull_margin, *v.hull_margin))
          << *q.hull_margin << " vs " << *v.hull_margin;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BothContactModels, QualityVectors,
                         ::testing::Values(kPointVectors, kSoftFingerVectors),
                         [](const ::testing::TestParamInfo<VectorFile>& info) {
                           return info.param.soft_fingers ? "SoftFinger" : "Point";
                         });

TEST(QualityFormulas, ReachabilityPenalty) {
  EXPECT_EQ(ReachabilityPenalty(0.3, 0.5, 4.0), 0.0);
  EXPECT_EQ(ReachabilityPenalty(0.5, 0.5, 4.0), 0.0);
  EXPECT_NEAR(ReachabilityPenalty(0.75, 0.5, 4.0), std::exp(1.0) - 1.0, 1e-15);
  EXPECT_NEAR(Objective(0.2, 0.75, 0.5, 4.0), 0.2 - (std::exp(1.0) - 1.0), 1e-15);
}

}  // namespace
}  // namespace graspd
