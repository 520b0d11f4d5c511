// The soft-finger contact model (SPEC.md, "Soft-finger contacts"): its wrenches, how it relates
// to point contacts, the two-finger pinch it exists for, and its parameter checks.
#include <cmath>
#include <vector>

#include "core/quality/contact_wrenches.h"
#include "core/quality/grasp_quality.h"
#include "gtest/gtest.h"
#include "tests/core/quality/random_grasps.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::RandomGrasp;
using ::graspd::testing::RandomGraspGenerator;

constexpr double kCertificateTolerance = 1e-9;

FrictionModel SoftFinger(double gamma, double mu = 0.5) {
  FrictionModel model;
  model.mu = mu;
  model.contact_model = ContactModel::kSoftFinger;
  model.torsional_friction = gamma;
  return model;
}

TEST(SoftFingerWrenches, ConeEdgesThenTwoTorsionalWrenches) {
  FrictionModel model = SoftFinger(0.1);
  model.cone_edges = 6;
  model.center_of_mass = Vec3(0.1, -0.2, 0.05);
  model.torque_scale = 2.0;
  const Vec3 p(0.3, 0.4, -0.5);
  const Vec3 n = Vec3(1, 2, -2).normalized();
  EXPECT_EQ(WrenchesPerContact(model), 8);
  std::vector<Vec6> soft;
  AppendContactWrenches(p, n, model, &soft);
  ASSERT_EQ(soft.size(), 8u);

  FrictionModel point = model;
  point.contact_model = ContactModel::kPoint;
  EXPECT_EQ(WrenchesPerContact(point), 6);
  std::vector<Vec6> cone;
  AppendContactWrenches(p, n, point, &cone);
  ASSERT_EQ(cone.size(), 6u);
  for (size_t j = 0; j < cone.size(); ++j) EXPECT_EQ(soft[j], cone[j]) << "edge " << j;

  const Vec3 lever = p - model.center_of_mass;
  for (int s = 0; s < 2; ++s) {
    const double sign = s == 0 ? 1.0 : -1.0;
    const Vec6& w = soft[6 + s];
    EXPECT_EQ(w.head<3>(), n);
    const Vec3 expected = (lever.cross(n) + sign * 0.1 * n) / 2.0;
    EXPECT_NEAR((w.tail<3>() - expected).norm(), 0.0, 1e-15) << "s = " << sign;
  }
}

// At gamma = 0 the two torsional wrenches are the mean of the cone edges, inside their hull, so
// they are left out and the answer is the point contacts' bit for bit.
TEST(SoftFingerWrenches, GammaZeroIsPointContactsExactly) {
  RandomGraspGenerator gen(31);
  QualityEvaluator evaluator;
  int closed = 0;
  for (int t = 0; t < 200; ++t) {
    const int m = gen.UniformInt(2, 5);
    RandomGrasp g = gen.Next(m, gen.UniformInt(3, 10));
    const std::vector<Vec6> point = GraspWrenches(g.contacts, g.normals, g.model);
    g.model.contact_model = ContactModel::kSoftFinger;
    g.model.torsional_friction = 0.0;
    const std::vector<Vec6> soft = GraspWrenches(g.contacts, g.normals, g.model);
    ASSERT_EQ(soft, point);
    const QualityResult a = evaluator.Evaluate(point);
    const QualityResult b = evaluator.Evaluate(soft);
    EXPECT_EQ(a.q, b.q);
    EXPECT_EQ(a.force_closed, b.force_closed);
    closed += a.force_closed;
  }
  EXPECT_GT(closed, 0);
}

// The torsional wrenches at gamma1 < gamma2 are convex combinations of the ones at gamma2 (and
// of their mean, inside the cone's hull), so the hull only grows with gamma: Q is non-decreasing
// in gamma and never below the point contacts'.
TEST(SoftFingerQuality, NonDecreasingInGammaAndAtLeastPointContacts) {
  RandomGraspGenerator gen(37);
  QualityEvaluator evaluator;
  int gained = 0;
  const int grasps = 200;
  for (int t = 0; t < grasps; ++t) {
    RandomGrasp g = gen.Next(gen.UniformInt(2, 4), gen.UniformInt(4, 8));
    const double point_q = evaluator.Evaluate(GraspWrenches(g.contacts, g.normals, g.model)).q;
    g.model.contact_model = ContactModel::kSoftFinger;
    double previous = point_q;
    for (const double gamma : {0.01, 0.05, 0.1, 0.3, 1.0}) {
      g.model.torsional_friction = gamma;
      const QualityResult q = evaluator.Evaluate(GraspWrenches(g.contacts, g.normals, g.model));
      EXPECT_GE(q.q, previous - kCertificateTolerance) << "grasp " << t << " gamma " << gamma;
      previous = q.q;
    }
    gained += previous > point_q + kCertificateTolerance;
  }
  EXPECT_GT(gained, grasps / 10);
}

// Two point contacts can never resist torque about the line through them; two soft fingers
// pinching a sphere across a diameter can, if there is friction.
TEST(SoftFingerQuality, TwoFingerPinchIsForceClosed) {
  QualityEvaluator evaluator;
  const std::vector<Vec3> contacts = {Vec3(0.8, 0.1, 0.0), Vec3(-0.8, 0.1, 0.0)};
  const std::vector<Vec3> normals = {Vec3(-1, 0, 0), Vec3(1, 0, 0)};

  FrictionModel point;
  point.mu = 0.5;
  EXPECT_FALSE(evaluator.Evaluate(GraspWrenches(contacts, normals, point)).force_closed);

  const QualityResult soft = evaluator.Evaluate(GraspWrenches(contacts, normals, SoftFinger(0.1)));
  EXPECT_TRUE(soft.force_closed);
  EXPECT_GT(soft.q, 0.0);

  // Without friction the fingers cannot hold a tangential load, torsion or not.
  EXPECT_FALSE(
      evaluator.Evaluate(GraspWrenches(contacts, normals, SoftFinger(0.1, 0.0))).force_closed);
}

TEST(SoftFingerParameters, OutOfRangeIsRejectedWithTheRange) {
  EXPECT_TRUE(ValidateFrictionModel(SoftFinger(0.0)).ok());
  EXPECT_TRUE(ValidateFrictionModel(SoftFinger(kMaxTorsionalFriction)).ok());
  for (const double gamma : {-0.01, 1.01, std::nan(""), double{INFINITY}}) {
    const absl::Status s = ValidateFrictionModel(SoftFinger(gamma));
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << gamma;
    EXPECT_NE(s.message().find("torsional_friction (gamma)"), absl::string_view::npos)
        << s.message();
    EXPECT_NE(s.message().find("from 0 to 1"), absl::string_view::npos) << s.message();
  }
  FrictionModel unknown;
  unknown.contact_model = static_cast<ContactModel>(7);
  const absl::Status s = ValidateFrictionModel(unknown);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("contact_model = 7"), absl::string_view::npos) << s.message();
}

}  // namespace
}  // namespace graspd
