// Vertex-sharing face adjacency (SPEC: one step joins two faces that share a vertex).
#pragma once

#include <cstdint>
#include <vector>

#include "absl/types/span.h"
#include "core/common/huge_page_vector.h"
#include "core/common/triangle_mesh.h"

namespace graspd {

// Compressed rows: neighbours(f) are the faces that share at least one vertex with f,
// excluding f itself, sorted ascending. Immutable once built; safe to share across threads.
class FaceAdjacency {
 public:
  FaceAdjacency() = default;
  explicit FaceAdjacency(const TriangleMesh& mesh);

  int num_faces() const { return static_cast<int>(offsets_.empty() ? 0 : offsets_.size() - 1); }
  absl::Span<const int32_t> neighbours(int face) const {
    return absl::MakeConstSpan(neighbours_.data() + offsets_[face],
                               offsets_[face + 1] - offsets_[face]);
  }

  // N^eta(face): faces within eta steps, face itself included, sorted ascending.
  // Faces for which `usable` is false are left out (but still connect others).
  std::vector<int32_t> Neighbourhood(int face, int eta, const std::vector<bool>& usable) const;
  // The same into `out` (cleared first), so a hot loop can reuse one buffer. Uses a
  // per-thread scratch array for eta >= 2: no allocation after warm-up; thread-safe.
  void NeighbourhoodInto(int face, int eta, const std::vector<bool>& usable,
                         std::vector<int32_t>* out) const;

  size_t ByteSize() const;

 private:
  HugePageVector<int64_t> offsets_;
  HugePageVector<int32_t> neighbours_;
};

}  // namespace graspd
