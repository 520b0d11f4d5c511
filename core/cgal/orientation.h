// Making a triangle soup consistently oriented, with CGAL behind a CGAL-free interface.
#pragma once

#include <cstdint>

#include "absl/status/status.h"
#include "core/common/triangle_mesh.h"

namespace graspd {

struct OrientationRepair {
  int64_t reoriented_faces = 0;     // faces whose vertex order was reversed for consistency
  bool flipped_inside_out = false;  // every face reversed so the surface bounds positive volume
  // Undirected edges of the faces with three distinct vertices that one face uses (boundary)
  // or more than two use (non-manifold): orientation pairs the edges anyway, so a loader's
  // report need not sort them again.
  int64_t boundary_edges = 0;
  int64_t non_manifold_edges = 0;
};

// Reverses the vertex order of faces of `mesh` in place so that faces sharing an edge traverse
// it in opposite directions and the surface's signed volume is positive. Face indices and
// vertex indices are preserved. InvalidArgument (saying why) if no consistent orientation
// exists (e.g. a Moebius strip or edges shared by more than two faces that cannot agree).
absl::Status OrientConsistently(TriangleMesh& mesh, OrientationRepair* repair);

}  // namespace graspd
