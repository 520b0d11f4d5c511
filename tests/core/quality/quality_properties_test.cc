// Properties of Q_mu and of the evaluator's certificates, on seeded random grasps.
#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "core/quality/contact_wrenches.h"
#include "core/quality/grasp_quality.h"
#include "core/quality/qhull_quality.h"
#include "gtest/gtest.h"
#include "tests/core/quality/random_grasps.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::RandomGrasp;
using ::graspd::testing::RandomGraspGenerator;
using ::graspd::testing::TestScale;
using ::graspd::testing::WithinReferenceTolerance;

// The evaluator's answers are exact up to its visibility tolerance (1e-11 of the wrench scale).
constexpr double kCertificateTolerance = 1e-9;
// Exact geometric identities evaluated in floating point.
constexpr double kRoundingTolerance = 1e-12;

int Scaled(int count) { return std::max(10, static_cast<int>(std::lround(count * TestScale()))); }

// A grasp on the unit sphere with inward normals tilted at random: usually force-closed.
RandomGrasp SphereGrasp(RandomGraspGenerator* gen, int m, int k, double mu) {
  RandomGrasp g;
  g.model.mu = mu;
  g.model.cone_edges = k;
  g.model.torque_scale = gen->Uniform(0.5, 2.0);
  g.model.center_of_mass = 0.2 * gen->Uniform(0, 1) * gen->UnitVector();
  for (int i = 0; i < m; ++i) {
    const Vec3 p = gen->UnitVector();
    g.contacts.push_back(p);
    g.normals.push_back((-p + gen->Uniform(0, 0.4) * gen->UnitVector()).normalized());
  }
  return g;
}

// Whether the tangent-basis axis choice of n is decided by a margin (no near-tie).
bool ClearAxisChoice(const Vec3& n) {
  Vec3 a = n.cwiseAbs();
  std::sort(a.data(), a.data() + 3);
  return a[1] - a[0] > 1e-3;
}

TEST(TangentBasis, OrthonormalAndTiesGoToTheFirstAxis) {
  Vec3 t1;
  Vec3 t2;
  TangentBasis(Vec3::UnitZ(), &t1, &t2);  // |x| == |y|: e = x
  EXPECT_TRUE(t1.isApprox(Vec3::UnitY()));
  EXPECT_TRUE(t2.isApprox(-Vec3::UnitX()));
  TangentBasis(Vec3(1, 1, 1).normalized(), &t1, &t2);  // all tie: e = x
  EXPECT_TRUE(t1.isApprox(Vec3(1, 1, 1).normalized().cross(Vec3::UnitX()).normalized()));
  RandomGraspGenerator gen(7);
  for (int t = 0; t < 1000; ++t) {
    const Vec3 n = gen.UnitVector();
    TangentBasis(n, &t1, &t2);
    EXPECT_NEAR(t1.norm(), 1.0, kRoundingTolerance);
    EXPECT_NEAR(t2.norm(), 1.0, kRoundingTolerance);
    EXPECT_NEAR(t1.dot(n), 0.0, kRoundingTolerance);
    EXPECT_NEAR(t2.dot(n), 0.0, kRoundingTolerance);
    EXPECT_NEAR(t1.dot(t2), 0.0, kRoundingTolerance);
    EXPECT_GT(n.cross(t1).dot(t2), 0.0);  // right-handed (n, t1, t2)
  }
}

TEST(ContactWrenches, ConeEdgesAndTorques) {
  FrictionModel model;
  model.mu = 0.7;
  model.cone_edges = 6;
  model.center_of_mass = Vec3(0.1, -0.2, 0.05);
  model.torque_scale = 0.5;
  const Vec3 p(0.3, 0.4, -0.5);
  const Vec3 n = Vec3(-0.2, 0.9, 0.1).normalized();
  std::vector<Vec6> w;
  AppendContactWrenches(p, n, model, &w);
  ASSERT_EQ(w.size(), 6u);
  Vec3 t1;
  Vec3 t2;
  TangentBasis(n, &t1, &t2);
  for (int j = 0; j < 6; ++j) {
    const Vec3 f = w[static_cast<size_t>(j)].head<3>();
    EXPECT_NEAR(f.dot(n), 1.0, kRoundingTolerance);  // not re-normalised
    EXPECT_NEAR((f - n).norm(), model.mu, kRoundingTolerance);
    EXPECT_NEAR((f - n).dot(t1), model.mu * std::cos(2 * M_PI * j / 6), kRoundingTolerance);
    const Vec3 torque = (p - model.center_of_mass).cross(f) / model.torque_scale;
    EXPECT_TRUE(w[static_cast<size_t>(j)].tail<3>().isApprox(torque, 1e-14));
  }
  EXPECT_TRUE((w[0].head<3>() - n).normalized().isApprox(t1));
}

// Q only depends on distances, and a 90-degree rotation about a coordinate axis maps the
// tangent basis of R n to +-R(t1, t2); a sign flip shifts the cone edges by k/2, the same set
// when k is even. (Odd k and general rotations do change Q: SPEC.md / tests/data/README.md.)
TEST(QualityProperties, InvariantUnder90DegreeRotations) {
  RandomGraspGenerator gen(11);
  QualityEvaluator evaluator;
  const Eigen::Matrix3d quarter[3] = {
      Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix().array().round().matrix(),
      Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix().array().round().matrix(),
      Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix().array().round().matrix()};
  int closed = 0;
  const int trials = Scaled(2000);
  for (int t = 0; t < trials; ++t) {
    const int m = gen.UniformInt(3, 5);
    const int k = 2 * gen.UniformInt(2, 5);
    RandomGrasp g = SphereGrasp(&gen, m, k, gen.Uniform(0.2, 1.2));
    bool clear = true;
    for (const Vec3& n : g.normals) clear = clear && ClearAxisChoice(n);
    if (!clear) continue;
    const QualityResult base = evaluator.Evaluate(GraspWrenches(g.contacts, g.normals, g.model));
    closed += base.force_closed;
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    const int turns = gen.UniformInt(1, 3);
    for (int i = 0; i < turns; ++i) rotation = quarter[gen.UniformInt(0, 2)] * rotation;
    RandomGrasp r = g;
    for (Vec3& p : r.contacts) p = rotation * p;
    for (Vec3& n : r.normals) n = rotation * n;
    r.model.center_of_mass = rotation * g.model.center_of_mass;
    const QualityResult rotated = evaluator.Evaluate(GraspWrenches(r.contacts, r.normals, r.model));
    EXPECT_EQ(rotated.force_closed, base.force_closed) << "trial " << t;
    EXPECT_TRUE(WithinReferenceTolerance(rotated.q, base.q))
        << "trial " << t << ": " << rotated.q << " vs " << base.q;
  }
  EXPECT_GT(closed, trials / 4);
}

// Without friction each contact contributes one wrench: at most 6 distinct points, a flat hull.
TEST(QualityProperties, ZeroFrictionIsNeverForceClosed) {
  RandomGraspGenerator gen(13);
  QualityEvaluator evaluator;
  for (int t = 0; t < Scaled(500); ++t) {
    const int m = 3 + t % 4;  // 3..6 contacts
    const RandomGrasp g = SphereGrasp(&gen, m, gen.UniformInt(3, 16), 0.0);
    const std::vector<Vec6> w = GraspWrenches(g.contacts, g.normals, g.model);
    const QualityResult q = evaluator.Evaluate(w);
    EXPECT_EQ(q.q, 0.0);
    EXPECT_FALSE(q.force_closed);
    EXPECT_TRUE(q.witness.isZero());  // flat: no separating direction is claimed
    if (m == 3) {
      const QhullQualityResult oracle = QhullQuality(w);
      EXPECT_EQ(oracle.q, 0.0);
      EXPECT_FALSE(oracle.hull_margin.has_value());
    }
  }
}

// With f = n + mu u_j, the edges at mu1 < mu2 are convex combinations of the contact's
// mu = 0 point n and its mu2 edges, and n is the mean of the mu2 edges (sum_j u_j = 0), so
// conv W(mu1) is inside conv W(mu2): Q is non-decreasing in mu, exactly. It is not strictly
// increasing in general (it stays 0 until force closure), so only monotonicity is asserted,
// up to the evaluator's tolerance.
TEST(QualityProperties, NonDecreasingInFriction) {
  RandomGraspGenerator gen(17);
  QualityEvaluator evaluator;
  int became_closed = 0;
  const int seeds = Scaled(300);
  for (int t = 0; t < seeds; ++t) {
    const int m = gen.UniformInt(3, 4);
    const int k = gen.UniformInt(3, 10);
    RandomGrasp g = SphereGrasp(&gen, m, k, 0.0);
    double previous = 0.0;
    bool was_closed = false;
    for (double mu = 0.0; mu <= 1.5; mu += 0.1) {
      g.model.mu = mu;
      const QualityResult q = evaluator.Evaluate(GraspWrenches(g.contacts, g.normals, g.model));
      EXPECT_GE(q.q, previous - kCertificateTolerance) << "seed " << t << " mu " << mu;
      EXPECT_FALSE(was_closed && !q.force_closed) << "seed " << t << " mu " << mu;
      if (q.force_closed && !was_closed) ++became_closed;
      was_closed = q.force_closed;
      previous = q.q;
    }
  }
  EXPECT_GT(became_closed, seeds / 4);
}

// QualityUpperBound is a bound for any unit directions, tight at the witness; the witness
// certifies the answer both ways.
TEST(QualityProperties, UpperBoundAndWitness) {
  RandomGraspGenerator gen(19);
  QualityEvaluator evaluator;
  int closed = 0;
  int open = 0;
  const int trials = Scaled(2000);
  for (int t = 0; t < trials; ++t) {
    const int m = gen.UniformInt(3, 4);
    const RandomGrasp g = gen.Next(m, gen.UniformInt(4, 8));
    const std::vector<Vec6> w = GraspWrenches(g.contacts, g.normals, g.model);
    const QualityResult q = evaluator.Evaluate(w);
    std::vector<Vec6> dirs;
    for (int i = 0; i < 20; ++i) dirs.push_back(Vec6::Random().normalized());
    // Q <= h(u) for every unit u when force-closed; a bound <= the margin proves Q == 0.
    const double bound = QualityUpperBound(w, dirs);
    if (q.force_closed) {
      EXPECT_GE(bound, q.q - kRoundingTolerance);
    }
    if (bound <= kForceClosureMargin) {
      EXPECT_FALSE(q.force_closed);
    }
    if (q.force_closed) {
      ++closed;
      EXPECT_NEAR(q.witness.norm(), 1.0, kRoundingTolerance);
      EXPECT_NEAR(SupportValue(w, q.witness), q.q, kRoundingTolerance);
      dirs.push_back(q.witness);
      EXPECT_NEAR(QualityUpperBound(w, dirs), q.q, kRoundingTolerance);
      // And q itself is right (the oracle comparison test does this at scale).
      if (t % 4 != 0) continue;
      const QhullQualityResult oracle = QhullQuality(w);
      if (oracle.hull_margin && std::abs(*oracle.hull_margin) > 1e-7) {
        EXPECT_TRUE(WithinReferenceTolerance(q.q, oracle.q));
      }
    } else if (!q.witness.isZero()) {
      ++open;
      EXPECT_NEAR(q.witness.norm(), 1.0, kRoundingTolerance);
      // A separating direction: every wrench is (up to the margin) on one side.
      EXPECT_LE(SupportValue(w, q.witness), kForceClosureMargin + kCertificateTolerance);
      EXPECT_LE(QualityUpperBound(w, std::vector<Vec6>{q.witness}),
                kForceClosureMargin + kCertificateTolerance);
    }
  }
  EXPECT_GT(closed, trials / 10);
  EXPECT_GT(open, trials / 10);
}

// Evaluate's extra bound directions: unit, valid bounds (Q <= h(u)), appended after what the
// vector held, at most max_extra of them, and they leave the answer itself unchanged.
TEST(QualityProperties, ExtraDirectionsAreUnitBounds) {
  RandomGraspGenerator gen(31);
  QualityEvaluator evaluator;
  QualityEvaluator plain;
  constexpr int kMaxExtra = 8;
  int closed = 0;
  int closed_with_extras = 0;
  int open_with_extras = 0;
  const int trials = Scaled(2000);
  for (int t = 0; t < trials; ++t) {
    const int m = gen.UniformInt(2, 4);
    const RandomGrasp g = t % 2 == 0
                              ? gen.Next(m, gen.UniformInt(4, 8))
                              : SphereGrasp(&gen, m, gen.UniformInt(4, 8), gen.Uniform(0.3, 1.2));
    const std::vector<Vec6> w = GraspWrenches(g.contacts, g.normals, g.model);
    const Vec6 sentinel = Vec6::Constant(7.0);
    std::vector<Vec6> extra = {sentinel};
    const int max_extra = t % 5 == 0 ? 1 : kMaxExtra;
    const QualityResult q = evaluator.Evaluate(w, &extra, max_extra);
    const QualityResult reference = plain.Evaluate(w);
    ASSERT_FALSE(extra.empty());
    EXPECT_EQ(extra.front(), sentinel) << "trial " << t;
    extra.erase(extra.begin());
    EXPECT_LE(static_cast<int>(extra.size()), max_extra) << "trial " << t;
    EXPECT_EQ(q.q, reference.q) << "trial " << t;
    EXPECT_EQ(q.force_closed, reference.force_closed) << "trial " << t;
    EXPECT_EQ(q.witness, reference.witness) << "trial " << t;
    if (q.witness.isZero()) {
      EXPECT_TRUE(extra.empty()) << "trial " << t;  // flat: no polytope, no directions
      continue;
    }
    // Q <= h(u) for every unit u when force-closed; a bound <= the margin proves Q == 0 (when
    // the origin is outside, h(u) may be negative).
    for (const Vec6& u : extra) {
      EXPECT_NEAR(u.norm(), 1.0, kRoundingTolerance) << "trial " << t;
      if (q.force_closed) {
        EXPECT_GE(SupportValue(w, u), q.q - kRoundingTolerance) << "trial " << t;
      }
    }
    if (!extra.empty() && q.force_closed) {
      EXPECT_GE(QualityUpperBound(w, extra), q.q - kRoundingTolerance) << "trial " << t;
    }
    if (!extra.empty() && QualityUpperBound(w, extra) <= kForceClosureMargin) {
      EXPECT_FALSE(q.force_closed) << "trial " << t;
    }
    if (q.force_closed) {
      ++closed;
      closed_with_extras += !extra.empty();
      // With the witness added the bound is tight.
      extra.push_back(q.witness);
      EXPECT_NEAR(QualityUpperBound(w, extra), q.q, kRoundingTolerance) << "trial " << t;
    } else {
      open_with_extras += !extra.empty();
    }
  }
  EXPECT_GT(closed, trials / 10);
  EXPECT_EQ(closed_with_extras, closed);  // a 6-D inner polytope has >= 7 facets
  EXPECT_GT(open_with_extras, 0);
  // Without an output vector or with max_extra <= 0 nothing happens.
  const RandomGrasp g = SphereGrasp(&gen, 3, 8, 1.0);
  const std::vector<Vec6> w = GraspWrenches(g.contacts, g.normals, g.model);
  std::vector<Vec6> none;
  evaluator.Evaluate(w, &none, 0);
  EXPECT_TRUE(none.empty());
  evaluator.Evaluate(w, nullptr, kMaxExtra);
}

TEST(QualityProperties, FewWrenchesAreFlat) {
  QualityEvaluator evaluator;
  std::vector<Vec6> w;
  for (int i = 0; i < 6; ++i) {
    w.push_back(Vec6::Unit(i));
    const QualityResult q = evaluator.Evaluate(w);
    EXPECT_EQ(q.q, 0.0);
    EXPECT_TRUE(q.witness.isZero());
  }
  // The cross-polytope +-e_i: Q = 1/sqrt(6), every facet at the same distance.
  for (int i = 0; i < 6; ++i) w.push_back(-Vec6::Unit(i));
  const QualityResult q = evaluator.Evaluate(w);
  EXPECT_TRUE(q.force_closed);
  EXPECT_NEAR(q.q, 1.0 / std::sqrt(6.0), kRoundingTolerance);
  EXPECT_NEAR(QhullQuality(w).q, 1.0 / std::sqrt(6.0), kRoundingTolerance);
  // Moving the set off the origin: not force-closed, with a separating witness.
  for (Vec6& x : w) x += 2.0 * Vec6::Ones();
  const QualityResult shifted = evaluator.Evaluate(w);
  EXPECT_FALSE(shifted.force_closed);
  EXPECT_LE(SupportValue(w, shifted.witness), kForceClosureMargin);
}

// The exhaustive fallback path agrees with the fast path (and so with qhull).
TEST(QualityProperties, ExhaustiveFallbackAgrees) {
  RandomGraspGenerator gen(29);
  QualityEvaluator evaluator;
  int closed = 0;
  const int trials = Scaled(60);
  for (int t = 0; t < trials; ++t) {
    const RandomGrasp g = gen.Next(3, gen.UniformInt(4, 6));
    const std::vector<Vec6> w = GraspWrenches(g.contacts, g.normals, g.model);
    const QualityResult fast = evaluator.Evaluate(w);
    const std::optional<QualityResult> slow = evaluator.EvaluateExhaustive(w);
    ASSERT_TRUE(slow.has_value());
    EXPECT_EQ(slow->force_closed, fast.force_closed) << "trial " << t;
    EXPECT_TRUE(WithinReferenceTolerance(slow->q, fast.q)) << slow->q << " vs " << fast.q;
    closed += fast.force_closed;
  }
  EXPECT_GT(closed, 0);
  EXPECT_FALSE(evaluator.EvaluateExhaustive(std::vector<Vec6>(29, Vec6::Ones())).has_value());
}

TEST(QhullOracle, FlatInputIsSilentAndNullopt) {
  RandomGraspGenerator gen(23);
  const RandomGrasp g = SphereGrasp(&gen, 2, 8, 0.5);  // two contacts span at most 5 dimensions
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  const QhullQualityResult q = QhullQuality(GraspWrenches(g.contacts, g.normals, g.model));
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_FALSE(q.hull_margin.has_value());
  EXPECT_EQ(q.q, 0.0);
}

}  // namespace
}  // namespace graspd
