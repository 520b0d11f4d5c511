// Garland-Heckbert quadric edge collapse onto existing vertices, by meshoptimizer
// (`meshopt_simplify`): the fast simplifier of the hierarchy's levels (Sec. IV-B, Eq. 3).
//
// Every output vertex is an input vertex, copied bit for bit (meshoptimizer only chooses which
// vertices stay; it is given float copies of the positions, the output keeps the doubles).
// Measured against the hierarchy's own simplifiers in bench/hierarchy_benchmark and
// solver_benchmark (--simplifier meshopt); not used by the service: with float positions its
// choices change with the last bits of the input, so a mesh translated by 1e9 gets other levels
// (and another grasp) than the same mesh at the origin (tests/core/mesh/
// placement_exactness_test.cc fails with it).
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "core/common/triangle_mesh.h"

namespace graspd::bench {

struct MeshoptSimplificationStats {
  int64_t dropped_faces = 0;  // output faces removed as degenerate or non-manifold
};

// Collapses edges of `mesh` (whose vertices should lie in a unit-sized frame, e.g. the
// normalised one: they are rounded to float for meshoptimizer) until it has at most
// `target_faces` faces or no collapse is left. The result is compact (only used vertices, in
// order of first use), has no repeated or zero-area face, and is edge-manifold with every
// directed edge used once: faces that break this after the collapses are dropped (rare; see
// `stats`). InvalidArgument if target_faces < 4 or an index is out of range,
// FailedPrecondition if no usable face is left.
absl::StatusOr<TriangleMesh> SimplifyOntoInputVertices(const TriangleMesh& mesh,
                                                       int64_t target_faces,
                                                       MeshoptSimplificationStats* stats = nullptr);

// As a hierarchy level wants it (MeshHierarchy's SimplifyFunction): SimplifyOntoInputVertices,
// finished by SimplifyByQuadrics (CGAL) when meshoptimizer stops more than 10 % + 2 faces above
// the target or fails.
absl::StatusOr<TriangleMesh> SimplifyLevelWithMeshopt(const TriangleMesh& mesh,
                                                      int64_t target_faces);

}  // namespace graspd::bench
