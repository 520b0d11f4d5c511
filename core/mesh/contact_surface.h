// The candidate contacts of one mesh: a midpoint and an inward unit normal per face.
#pragma once

#include <vector>

#include "core/common/eigen_types.h"
#include "core/common/huge_page_vector.h"
#include "core/common/triangle_mesh.h"
#include "core/mesh/face_adjacency.h"

namespace graspd {

// Built from a mesh in the frame Q is computed in (level 0's normalised frame).
// Immutable once built; safe to share across threads.
class ContactSurface {
 public:
  ContactSurface() = default;
  explicit ContactSurface(const TriangleMesh& mesh);

  int num_faces() const { return static_cast<int>(midpoints_.size()); }
  // Centroid of the face's three vertices.
  const Vec3& midpoint(int face) const { return midpoints_[face]; }
  // -normalize((b - a) x (c - a)); zero for a degenerate face.
  const Vec3& inward_normal(int face) const { return inward_normals_[face]; }
  // False for zero-area faces, which keep their index but are never contacts.
  bool usable(int face) const { return usable_[face]; }
  const std::vector<bool>& usable_mask() const { return usable_; }
  int num_usable() const { return num_usable_; }
  const FaceAdjacency& adjacency() const { return adjacency_; }

  // N^eta(face) restricted to usable faces (face included), sorted ascending.
  std::vector<int32_t> Neighbourhood(int face, int eta) const {
    return adjacency_.Neighbourhood(face, eta, usable_);
  }
  // The same into a reusable buffer (see FaceAdjacency::NeighbourhoodInto).
  void NeighbourhoodInto(int face, int eta, std::vector<int32_t>* out) const {
    adjacency_.NeighbourhoodInto(face, eta, usable_, out);
  }

  size_t ByteSize() const;

 private:
  HugePageVector<Vec3> midpoints_;
  HugePageVector<Vec3> inward_normals_;
  std::vector<bool> usable_;
  int num_usable_ = 0;
  FaceAdjacency adjacency_;
};

}  // namespace graspd
