// The input check the level simplifiers share (core/hierarchy/edge_collapse, CGAL's in
// core/cgal/quadric_simplification, meshoptimizer's in bench/): which faces they simplify.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/common/eigen_types.h"
#include "core/common/triangle_mesh.h"

namespace graspd {

// Whether the triangle (a, b, c) has exactly zero area in double: no normal, no plane.
inline bool ExactlyDegenerate(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  return n.x() == 0.0 && n.y() == 0.0 && n.z() == 0.0;
}

// keep[f] = 1 for the faces of `mesh` a simplifier uses, 0 for the zero-area ones (a repeated
// index or exactly degenerate positions: they carry no quadric and would only block collapses).
// InvalidArgument "face F references vertex V of N" for the first index out of range.
inline absl::StatusOr<std::vector<char>> NondegenerateFaceMask(const TriangleMesh& mesh) {
  const int64_t nv = mesh.num_vertices();
  std::vector<char> keep(mesh.faces.size(), 1);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    for (int32_t v : t) {
      if (v < 0 || v >= nv) {
        return absl::InvalidArgumentError(
            absl::StrCat("face ", f, " references vertex ", v, " of ", nv));
      }
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
        ExactlyDegenerate(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]])) {
      keep[f] = 0;
    }
  }
  return keep;
}

}  // namespace graspd
