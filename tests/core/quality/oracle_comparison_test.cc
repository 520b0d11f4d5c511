// The fast evaluator against the qhull oracle on many random grasps (force-closed and not), with
// point contacts and with soft fingers.
#include <chrono>
#include <cmath>
#include <cstdio>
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

// Grasps whose qhull margin is this close to 0 are ambiguous (force closure decided by rounding).
constexpr double kAmbiguousMargin = 1e-7;
// A witness's support value may exceed its claimed value by no more than this.
constexpr double kWitnessTolerance = 1e-9;
// At most this fraction of the grasps may be skipped as ambiguous. About 0.9 % are: mostly the
// cube family, whose half-grid positions and axis-aligned normals put the origin exactly on a
// facet plane (Q = 0 in exact arithmetic, +-1e-16 after rounding).
constexpr double kMaxSkippedFraction = 0.02;
constexpr int kShards = 10;
constexpr int kGraspsPerShard = 10000;
constexpr int kSoftFingerShards = 3;
constexpr int kSoftFingerGraspsPerShard = 4000;

// Sizes: mostly small hulls, because qhull's cost grows steeply with the point count (about
// 0.04 ms when flat, 0.3-0.9 ms for 12-18 points, 2-3 ms for 24, 20-45 ms for 64-96), yet
// every shard covers m = 2..6 and k = 4..16.
void PickSize(RandomGraspGenerator* gen, int* m, int* k) {
  const int r = gen->UniformInt(0, 999);
  if (r < 300) {  // two contacts: always flat
    *m = 2;
    *k = gen->UniformInt(4, 16);
  } else if (r < 770) {
    *m = 3;
    *k = gen->UniformInt(4, 6);
  } else if (r < 920) {
    *m = gen->UniformInt(4, 6);
    *k = 4;
  } else if (r < 995) {  // the paper's size
    *m = 3;
    *k = gen->UniformInt(7, 8);
  } else {
    *m = gen->UniformInt(3, 6);
    *k = gen->UniformInt(4, 16);
  }
}

// Soft fingers: mostly the two-contact pinch (no longer flat: 2 (k + 2) wrenches), the rest m = 3
// and 4 with small k; gamma uniform up to 0.3 (a few at 0, which must equal point contacts).
void PickSoftFingerSize(RandomGraspGenerator* gen, int* m, int* k) {
  const int r = gen->UniformInt(0, 999);
  if (r < 500) {
    *m = 2;
    *k = gen->UniformInt(4, 8);
  } else if (r < 900) {
    *m = 3;
    *k = gen->UniformInt(4, 6);
  } else {
    *m = 4;
    *k = 4;
  }
}

// Compares `count` grasps of the generator seeded with `seed`; soft_fingers picks the model.
void CompareWithQhull(int shard, unsigned seed, int count, bool soft_fingers) {
  RandomGraspGenerator gen(seed);
  QualityEvaluator evaluator;
  int skipped = 0;
  std::vector<int> skipped_by_family(::graspd::testing::kGraspFamilies, 0);
  int force_closed = 0;
  int flat = 0;
  int failures = 0;
  double fast_seconds = 0;
  double qhull_seconds = 0;
  for (int t = 0; t < count; ++t) {
    int m;
    int k;
    if (soft_fingers) {
      PickSoftFingerSize(&gen, &m, &k);
    } else {
      PickSize(&gen, &m, &k);
    }
    RandomGrasp g = gen.Next(m, k);
    if (soft_fingers) {
      g.model.contact_model = ContactModel::kSoftFinger;
      g.model.torsional_friction = gen.UniformInt(0, 19) == 0 ? 0.0 : gen.Uniform(0.0, 0.3);
    }
    const std::vector<Vec6> w = GraspWrenches(g.contacts, g.normals, g.model);
    const auto t0 = std::chrono::steady_clock::now();
    const QualityResult fast = evaluator.Evaluate(w);
    const auto t1 = std::chrono::steady_clock::now();
    const QhullQualityResult oracle = QhullQuality(w);
    const auto t2 = std::chrono::steady_clock::now();
    fast_seconds += std::chrono::duration<double>(t1 - t0).count();
    qhull_seconds += std::chrono::duration<double>(t2 - t1).count();
    if (oracle.hull_margin.has_value() && std::abs(*oracle.hull_margin) < kAmbiguousMargin) {
      // Force closure is decided by rounding here (typically a symmetric grasp whose origin
      // lies on a facet in exact arithmetic), but Q must still be about 0.
      ++skipped;
      ++skipped_by_family[g.family];
      EXPECT_LE(fast.q, kAmbiguousMargin + kWitnessTolerance);
      continue;
    }
    if (!oracle.hull_margin.has_value()) ++flat;
    const bool oracle_closed = oracle.q > 0;
    force_closed += oracle_closed;
    const bool ok =
        fast.force_closed == oracle_closed && WithinReferenceTolerance(fast.q, oracle.q);
    if (!ok && ++failures <= 10) {
      ADD_FAILURE() << "shard " << shard << " grasp " << t << " family " << g.family << " m=" << m
                    << " k=" << k << " mu=" << g.model.mu << ": fast q=" << fast.q
                    << " closed=" << fast.force_closed << ", qhull q=" << oracle.q
                    << " margin=" << (oracle.hull_margin ? *oracle.hull_margin : NAN);
    }
    // The witness certifies the answer.
    if (fast.force_closed) {
      EXPECT_NEAR(fast.witness.norm(), 1.0, 1e-12);
      EXPECT_NEAR(SupportValue(w, fast.witness), fast.q, kWitnessTolerance);
    } else if (!fast.witness.isZero()) {
      EXPECT_LE(SupportValue(w, fast.witness), kWitnessTolerance);
    }
  }
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(evaluator.stats().fallbacks, 0);
  EXPECT_LE(skipped, kMaxSkippedFraction * count);
  EXPECT_GT(force_closed, count / 10);
  EXPECT_LT(force_closed, count - count / 10);
  std::printf("%s shard %d: %d grasps, %d force-closed, %d flat, %d skipped (by family:",
              soft_fingers ? "soft-finger" : "point", shard, count, force_closed, flat, skipped);
  for (const int s : skipped_by_family) std::printf(" %d", s);
  std::printf("), %lld retries; fast %.2f us/eval, qhull %.1f us/eval\n", evaluator.stats().retries,
              1e6 * fast_seconds / count, 1e6 * qhull_seconds / count);
}

class OracleComparison : public ::testing::TestWithParam<int> {};

TEST_P(OracleComparison, MatchesQhull) {
  const int shard = GetParam();
  const int count = std::max(1, static_cast<int>(std::lround(kGraspsPerShard * TestScale())));
  CompareWithQhull(shard, 0x5eed0000u + static_cast<unsigned>(shard), count, false);
}

INSTANTIATE_TEST_SUITE_P(Shards, OracleComparison, ::testing::Range(0, kShards));

class SoftFingerOracleComparison : public ::testing::TestWithParam<int> {};

TEST_P(SoftFingerOracleComparison, MatchesQhull) {
  const int shard = GetParam();
  const int count =
      std::max(1, static_cast<int>(std::lround(kSoftFingerGraspsPerShard * TestScale())));
  CompareWithQhull(shard, 0x50f70000u + static_cast<unsigned>(shard), count, true);
}

INSTANTIATE_TEST_SUITE_P(Shards, SoftFingerOracleComparison,
                         ::testing::Range(0, kSoftFingerShards));

}  // namespace
}  // namespace graspd
