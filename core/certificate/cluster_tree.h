// A binary cluster tree over the usable faces of one ContactSurface, for bounding whole groups
// of contacts at once (optimality_bound.h). Each node bounds its faces' midpoints by a ball and
// their inward normals by a cone, both computed exactly over its member faces.
#pragma once

#include <cstdint>
#include <vector>

#include "core/common/eigen_types.h"
#include "core/mesh/contact_surface.h"

namespace graspd {

struct ClusterNode {
  Vec3 center = Vec3::Zero();  // every member midpoint p has |p - center| <= radius
  double radius = 0.0;
  Vec3 axis = Vec3::UnitZ();  // unit; every member normal n has angle(n, axis) <= half_angle
  double half_angle = 0.0;    // in [0, pi]; pi when the normals have no meaningful mean
  int32_t begin = 0;          // members: ClusterTree::faces()[begin, end)
  int32_t end = 0;
  int32_t left = -1;  // children (both -1 for a leaf of one face)
  int32_t right = -1;
  int32_t representative = -1;  // the member face whose midpoint is nearest `center`

  bool is_leaf() const { return left < 0; }
  int32_t size() const { return end - begin; }
};

class ClusterTree {
 public:
  // Median splits along the widest axis of the 6-D points (midpoint, normal_weight * normal),
  // down to leaves of one face. Node 0 is the root (absent if the surface has no usable face).
  // A small normal weight keeps clusters compact in space, which the bounds prefer
  // (optimality_bound.cc).
  explicit ClusterTree(const ContactSurface& surface, double normal_weight = 0.1);

  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  const ClusterNode& node(int32_t index) const { return nodes_[index]; }
  // Usable face indices, permuted so that every node's members are contiguous.
  const std::vector<int32_t>& faces() const { return faces_; }
  // The face of a leaf.
  int32_t LeafFace(int32_t index) const { return faces_[nodes_[index].begin]; }

 private:
  int32_t Build(int32_t begin, int32_t end, const ContactSurface& surface, double normal_weight);
  void FitBounds(const ContactSurface& surface, ClusterNode* node) const;

  std::vector<ClusterNode> nodes_;
  std::vector<int32_t> faces_;
};

// The angle between two vectors, accurate near 0 and pi (atan2 of |x| and the dot product,
// unlike acos); 0 if either is zero.
double AngleBetween(const Vec3& x, const Vec3& y);

}  // namespace graspd
