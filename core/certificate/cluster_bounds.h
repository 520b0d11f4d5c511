// Bounds over clusters of contacts (ClusterTree nodes), for the branch and bound of
// optimality_bound.h: an upper bound on the support value of every wrench any member face can
// contribute, and a lower bound on the reachability of every grasp with one contact per cluster.
#pragma once

#include <vector>

#include "absl/types/span.h"
#include "core/certificate/cluster_tree.h"
#include "core/common/eigen_types.h"
#include "core/mesh/contact_surface.h"
#include "core/quality/contact_wrenches.h"

namespace graspd {

// Every bound adds this relative margin for rounding: kBoundRoundingMargin * max(1, the scale
// of the terms it sums), far above the error of the few dozen floating-point operations behind
// each term (and of the exact evaluator's own reported Q), far below any gap worth reporting.
inline constexpr double kBoundRoundingMargin = 1e-9;

class ClusterSupportBounder {
 public:
  // `tree` and `surface` (the tree's) must outlive this object. Not thread-safe (scratch).
  ClusterSupportBounder(const ClusterTree& tree, const ContactSurface& surface,
                        const FrictionModel& model);

  // An upper bound on <u, w> over every wrench w (WrenchesPerContact of them,
  // AppendContactWrenches) of every member face of `node`, for a unit u = (a, b). For a leaf: the
  // exact support value of its face's wrenches plus the margin.
  double SupportBound(int32_t node, const Vec6& u);

 private:
  const ClusterTree& tree_;
  const ContactSurface& surface_;
  FrictionModel model_;
  std::vector<Vec6> scratch_;
};

// A lower bound on R(g) (Eq. 1) of every grasp with contact i in cluster i (clusters may repeat;
// each with its midpoints' ball), from the balls' distances. Exact (less the rounding margin) for
// two single points.
double ReachabilityLowerBound(absl::Span<const ClusterNode* const> clusters);

}  // namespace graspd
