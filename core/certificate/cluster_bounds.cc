#include "core/certificate/cluster_bounds.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/quality/grasp_quality.h"

namespace graspd {
namespace {

// max of cos(phi) + mu sin(phi) over phi in [lo, hi], 0 <= lo <= hi <= pi. It is
// sqrt(1 + mu^2) cos(phi - atan(mu)), unimodal on [0, pi] with its peak at atan(mu) in
// [0, pi/2]: the peak if it lies in the interval, else the end nearest to it.
double MaxConeEdgeProjection(double lo, double hi, double mu) {
  const double peak = std::atan(mu);
  const double phi = std::clamp(peak, lo, hi);
  return std::cos(phi) + mu * std::sin(phi);
}

}  // namespace

ClusterSupportBounder::ClusterSupportBounder(const ClusterTree& tree, const ContactSurface& surface,
                                             const FrictionModel& model)
    : tree_(tree), surface_(surface), model_(model) {}

double ClusterSupportBounder::SupportBound(int32_t index, const Vec6& u) {
  const ClusterNode& node = tree_.node(index);
  const double rho = model_.torque_scale;
  const double mu = model_.mu;
  const Vec3 a = u.head<3>(), b = u.tail<3>();
  const bool soft =
      model_.contact_model == ContactModel::kSoftFinger && model_.torsional_friction > 0;
  const double gamma = soft ? model_.torsional_friction : 0.0;
  const double scale =
      std::sqrt(1 + mu * mu) *
      (a.norm() +
       b.norm() * ((node.center - model_.center_of_mass).norm() + node.radius + gamma) / rho);
  const double margin = kBoundRoundingMargin * std::max(1.0, scale);
  if (node.is_leaf()) {
    const int32_t face = tree_.LeafFace(index);
    scratch_.clear();
    AppendContactWrenches(surface_.midpoint(face), surface_.inward_normal(face), model_, &scratch_);
    return SupportValue(scratch_, u) + margin;
  }
  // A wrench of a face with midpoint p and inward normal n is w = (f, (p - z) x f / rho) with
  // f = n + mu t, t a unit vector orthogonal to n (the k cone edges lie on that circle), and
  // <u, w> = a.f + b.((p - z) x f) / rho = f.v(p), v(p) = a + b x (p - z) / rho, since
  // b.(x x f) = f.(b x x).
  const Vec3 v_center = a + b.cross(node.center - model_.center_of_mass) / rho;
  // |v(p) - v(c)| = |b x (p - c)| / rho <= |b| radius / rho for every member midpoint p.
  const double delta = b.norm() * node.radius / rho;
  // f.v(p) <= f.v(c) + |f| delta, |f| = sqrt(1 + mu^2). With phi = angle(n, v(c)), the largest
  // f.v(c) over t orthogonal to n is |v(c)| (cos phi + mu sin phi) (t along v(c)'s part
  // orthogonal to n), and n in the cone puts phi in [phi0 - beta, phi0 + beta] ∩ [0, pi],
  // phi0 = angle(axis, v(c)) (triangle inequality for angles on the sphere).
  const double v_norm = v_center.norm();
  const double phi0 = AngleBetween(node.axis, v_center);
  const double phi_lo = std::max(0.0, phi0 - node.half_angle);
  const double phi_hi = std::min(std::numbers::pi, phi0 + node.half_angle);
  double bound =
      v_norm * MaxConeEdgeProjection(phi_lo, phi_hi, mu) + std::sqrt(1 + mu * mu) * delta;
  if (soft) {
    // The torsional wrenches (n, ((p - z) x n ± gamma n) / rho): <u, w> = n.v(p) ± gamma b.n /
    // rho <= n.v(c) + delta + gamma |b| / rho, and n.v(c) <= |v(c)| cos(phi_lo) (|n| = 1).
    bound = std::max(bound, v_norm * std::cos(phi_lo) + delta + gamma * b.norm() / rho);
  }
  return bound + margin;
}

double ReachabilityLowerBound(absl::Span<const ClusterNode* const> clusters) {
  const int m = static_cast<int>(clusters.size());
  if (m < 2) return 0.0;
  // |p_i - p_j| >= |c_i - c_j| - r_i - r_j for p_i, p_j in their balls.
  double sum = 0.0, largest = 0.0;
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      const double d = std::max(0.0, (clusters[i]->center - clusters[j]->center).norm() -
                                         clusters[i]->radius - clusters[j]->radius);
      sum += d;
      largest = std::max(largest, d);
    }
  }
  // m R = sum_k |p_k - psi|. For each pair |p_i - p_j| <= |p_i - psi| + |p_j - psi|: summed over
  // the m (m - 1) / 2 pairs, each k appears in m - 1 of them, so sum_{i<j} |p_i - p_j| <=
  // (m - 1) m R; and one pair alone gives |p_i - p_j| <= m R. (m = 2: R = |p_1 - p_2| / 2.)
  // The rounding margin keeps the bound below R computed in floating point.
  const double bound = std::max(sum / (m * (m - 1.0)), largest / m);
  return std::max(0.0, bound - kBoundRoundingMargin * std::max(1.0, bound));
}

}  // namespace graspd
