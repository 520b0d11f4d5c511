#include "core/certificate/cluster_tree.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace graspd {

double AngleBetween(const Vec3& x, const Vec3& y) {
  return std::atan2(x.cross(y).norm(), x.dot(y));
}

ClusterTree::ClusterTree(const ContactSurface& surface, double normal_weight) {
  for (int32_t f = 0; f < surface.num_faces(); ++f) {
    if (surface.usable(f)) faces_.push_back(f);
  }
  if (faces_.empty()) return;
  nodes_.reserve(2 * faces_.size() - 1);
  Build(0, static_cast<int32_t>(faces_.size()), surface, normal_weight);
}

int32_t ClusterTree::Build(int32_t begin, int32_t end, const ContactSurface& surface,
                           double normal_weight) {
  const int32_t index = static_cast<int32_t>(nodes_.size());
  nodes_.emplace_back();
  ClusterNode node;
  node.begin = begin;
  node.end = end;
  FitBounds(surface, &node);
  if (end - begin > 1) {
    auto point = [&](int32_t face) {
      Vec6 x;
      x << surface.midpoint(face), normal_weight * surface.inward_normal(face);
      return x;
    };
    Vec6 lo = point(faces_[begin]), hi = lo;
    for (int32_t i = begin + 1; i < end; ++i) {
      const Vec6 x = point(faces_[i]);
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const int32_t mid = begin + (end - begin) / 2;
    // Ties broken by face index, so that the tree does not depend on the standard library.
    std::nth_element(faces_.begin() + begin, faces_.begin() + mid, faces_.begin() + end,
                     [&](int32_t a, int32_t b) {
                       const double xa = point(a)[axis], xb = point(b)[axis];
                       return xa < xb || (xa == xb && a < b);
                     });
    node.left = Build(begin, mid, surface, normal_weight);
    node.right = Build(mid, end, surface, normal_weight);
  }
  nodes_[index] = node;
  return index;
}

void ClusterTree::FitBounds(const ContactSurface& surface, ClusterNode* node) const {
  // The ball: of two candidate centres (the midpoints' box centre and centroid), the one with
  // the smaller exact enclosing radius.
  Vec3 lo = surface.midpoint(faces_[node->begin]), hi = lo;
  Vec3 centroid = Vec3::Zero();
  Vec3 normal_sum = Vec3::Zero();
  for (int32_t i = node->begin; i < node->end; ++i) {
    const Vec3& p = surface.midpoint(faces_[i]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    centroid += p;
    normal_sum += surface.inward_normal(faces_[i]);
  }
  centroid /= node->size();
  double best_radius = -1.0;
  for (const Vec3& c : {Vec3(0.5 * (lo + hi)), centroid}) {
    double radius = 0.0;
    for (int32_t i = node->begin; i < node->end; ++i) {
      radius = std::max(radius, (surface.midpoint(faces_[i]) - c).norm());
    }
    if (best_radius < 0 || radius < best_radius) {
      best_radius = radius;
      node->center = c;
    }
  }
  node->radius = best_radius;
  // The cone: around the mean normal; a mean of (nearly) opposite normals says nothing.
  if (node->size() == 1) {
    node->axis = surface.inward_normal(faces_[node->begin]);
    node->half_angle = 0.0;
  } else if (normal_sum.norm() < 1e-9 * node->size()) {
    node->axis = Vec3::UnitZ();
    node->half_angle = std::numbers::pi;
  } else {
    node->axis = normal_sum.normalized();
    double beta = 0.0;
    for (int32_t i = node->begin; i < node->end; ++i) {
      beta = std::max(beta, AngleBetween(surface.inward_normal(faces_[i]), node->axis));
    }
    node->half_angle = std::min(beta, std::numbers::pi);
  }
  double nearest = -1.0;
  for (int32_t i = node->begin; i < node->end; ++i) {
    const double d = (surface.midpoint(faces_[i]) - node->center).squaredNorm();
    if (nearest < 0 || d < nearest) {
      nearest = d;
      node->representative = faces_[i];
    }
  }
}

}  // namespace graspd
