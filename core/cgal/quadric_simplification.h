// Garland-Heckbert quadric edge collapse (paper Sec. IV-B), with CGAL behind a CGAL-free
// interface so that only one translation unit pays CGAL's compile cost.
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "core/mesh/triangle_mesh.h"

namespace graspd {

// Collapses edges of `mesh` by the Garland-Heckbert quadric error metric until it has about
// `target_faces` faces. Stops early (returning a mesh with more faces) rather than degenerate
// it. Unused and degenerate parts are dropped. FailedPrecondition if the mesh cannot be turned
// into a CGAL surface mesh (non-manifold), InvalidArgument if target_faces < 4.
absl::StatusOr<TriangleMesh> SimplifyByQuadrics(const TriangleMesh& mesh, int64_t target_faces);

}  // namespace graspd
