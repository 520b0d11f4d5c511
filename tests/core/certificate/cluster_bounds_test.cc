// The cluster tree's balls and cones hold their faces, the per-cluster support bound is never
// below the support of any member face's wrenches, and the reachability bound never above the R
// of any grasp with one contact per cluster: property tests over random clusters, directions
// and friction models, both contact models.
#include "core/certificate/cluster_bounds.h"

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "core/certificate/cluster_tree.h"
#include "core/quality/grasp_quality.h"
#include "core/quality/objective.h"
#include "gtest/gtest.h"
#include "tests/core/search/search_test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::BundledHierarchy;

Vec6 RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  // Mixed scales of force and torque parts, so that both terms of the bound matter.
  const double torque = std::uniform_real_distribution<double>(0.0, 2.0)(rng);
  Vec6 u;
  u << g(rng), g(rng), g(rng), torque * g(rng), torque * g(rng), torque * g(rng);
  return u.normalized();
}

FrictionModel RandomModel(std::mt19937& rng, bool soft) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  FrictionModel model;
  model.mu = 1.5 * unit(rng);
  model.cone_edges = 3 + static_cast<int>(10 * unit(rng));
  model.torque_scale = 0.5 + 1.5 * unit(rng);
  model.center_of_mass = Vec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5) * 0.4;
  model.contact_model = soft ? ContactModel::kSoftFinger : ContactModel::kPoint;
  model.torsional_friction = soft ? unit(rng) : 0.05;
  return model;
}

TEST(ClusterTree, EveryNodeBoundsItsFaces) {
  for (const std::string mesh : {"spot.obj", "fandisk.obj"}) {
    const ContactSurface& surface = BundledHierarchy(mesh).level(2).contacts;
    const ClusterTree tree(surface);
    ASSERT_EQ(static_cast<int>(tree.faces().size()), surface.num_usable());
    ASSERT_EQ(tree.num_nodes(), 2 * surface.num_usable() - 1);
    for (int32_t i = 0; i < tree.num_nodes(); ++i) {
      const ClusterNode& node = tree.node(i);
      if (node.is_leaf()) {
        EXPECT_EQ(node.size(), 1);
        EXPECT_EQ(node.radius, 0.0);
      } else {
        EXPECT_EQ(tree.node(node.left).begin, node.begin);
        EXPECT_EQ(tree.node(node.left).end, tree.node(node.right).begin);
        EXPECT_EQ(tree.node(node.right).end, node.end);
      }
      bool has_representative = false;
      for (int32_t k = node.begin; k < node.end; ++k) {
        const int32_t f = tree.faces()[k];
        has_representative = has_representative || f == node.representative;
        EXPECT_LE((surface.midpoint(f) - node.center).norm(), node.radius + 1e-12);
        EXPECT_LE(AngleBetween(surface.inward_normal(f), node.axis), node.half_angle + 1e-12);
      }
      EXPECT_TRUE(has_representative);
    }
  }
}

TEST(ClusterSupportBound, NeverBelowAnyMemberWrench) {
  const ContactSurface& surface = BundledHierarchy("spot.obj").level(2).contacts;
  const ClusterTree tree(surface);
  int checked = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    std::mt19937 rng(seed);
    const FrictionModel model = RandomModel(rng, seed % 2 == 0);
    ClusterSupportBounder bounder(tree, surface, model);
    std::vector<Vec6> wrenches;
    for (int trial = 0; trial < 200; ++trial) {
      const int32_t index = std::uniform_int_distribution<int32_t>(0, tree.num_nodes() - 1)(rng);
      const ClusterNode& node = tree.node(index);
      const Vec6 u = RandomUnit(rng);
      const double bound = bounder.SupportBound(index, u);
      double exact = -1e300;
      for (int32_t k = node.begin; k < node.end; ++k) {
        const int32_t f = tree.faces()[k];
        wrenches.clear();
        AppendContactWrenches(surface.midpoint(f), surface.inward_normal(f), model, &wrenches);
        exact = std::max(exact, SupportValue(wrenches, u));
      }
      ASSERT_GE(bound, exact) << "seed " << seed << " node " << index << " size " << node.size();
      if (node.is_leaf()) {
        EXPECT_NEAR(bound, exact, 1e-8);
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 8000);
}

TEST(ReachabilityLowerBound, NeverAboveTheReachOfAnyGraspInTheClusters) {
  const ContactSurface& surface = BundledHierarchy("fandisk.obj").level(2).contacts;
  const ClusterTree tree(surface);
  int checked = 0, positive = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    std::mt19937 rng(seed);
    for (int trial = 0; trial < 100; ++trial) {
      const int m = std::uniform_int_distribution<int>(2, 5)(rng);
      std::vector<const ClusterNode*> clusters;
      for (int i = 0; i < m; ++i) {
        // Half the tree's nodes are leaves: most clusters are small, the bound often positive.
        const int32_t index = std::uniform_int_distribution<int32_t>(0, tree.num_nodes() - 1)(rng);
        clusters.push_back(&tree.node(index));
      }
      const double bound = ReachabilityLowerBound(clusters);
      positive += bound > 0;
      for (int sample = 0; sample < 20; ++sample) {
        std::vector<Vec3> contacts;
        for (const ClusterNode* c : clusters) {
          const int32_t k = std::uniform_int_distribution<int32_t>(c->begin, c->end - 1)(rng);
          contacts.push_back(surface.midpoint(tree.faces()[k]));
        }
        ASSERT_LE(bound, Reachability(contacts)) << "seed " << seed << " m " << m;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 60000);
  EXPECT_GT(positive, 1000);  // the bound says something
}

TEST(ReachabilityLowerBound, ExactUpToTheMarginForTwoLeaves) {
  const ContactSurface& surface = BundledHierarchy("spot.obj").level(3).contacts;
  const ClusterTree tree(surface);
  int32_t a = -1, b = -1;
  for (int32_t i = 0; i < tree.num_nodes() && b < 0; ++i) {
    if (!tree.node(i).is_leaf()) continue;
    (a < 0 ? a : b) = i;
  }
  ASSERT_GE(b, 0);
  const std::vector<const ClusterNode*> clusters = {&tree.node(a), &tree.node(b)};
  const double r = Reachability(
      std::vector<Vec3>{surface.midpoint(tree.LeafFace(a)), surface.midpoint(tree.LeafFace(b))});
  EXPECT_LE(ReachabilityLowerBound(clusters), r);
  EXPECT_NEAR(ReachabilityLowerBound(clusters), r, 2 * kBoundRoundingMargin);
}

}  // namespace
}  // namespace graspd
