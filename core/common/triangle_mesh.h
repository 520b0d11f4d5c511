// The triangle mesh type every part of core/ passes around.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/common/eigen_types.h"

namespace graspd {

// An indexed triangle mesh. Faces are counter-clockwise seen from outside (right-hand rule
// gives the outward normal). Which frame `vertices` are in is the owner's business; names
// such as `mesh_N` (normalised) and `mesh_O` (the caller's original frame) say it.
struct TriangleMesh {
  std::vector<Vec3> vertices;                 // #V positions
  std::vector<std::array<int32_t, 3>> faces;  // #F vertex-index triples

  int num_vertices() const { return static_cast<int>(vertices.size()); }
  int num_faces() const { return static_cast<int>(faces.size()); }
};

}  // namespace graspd
