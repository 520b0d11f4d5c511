// Garland-Heckbert quadric edge collapse (paper Sec. IV-B), with CGAL behind a CGAL-free
// interface so that only one translation unit pays CGAL's compile cost.
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "core/common/triangle_mesh.h"

namespace graspd {

// Collapses edges of `mesh` by the Garland-Heckbert quadric error metric until it has about
// `target_faces` faces. Stops early (returning a mesh with more faces) rather than degenerate
// it. Unused and degenerate parts are dropped. FailedPrecondition if the mesh cannot be turned
// into a CGAL surface mesh (non-manifold), InvalidArgument if target_faces < 4.
absl::StatusOr<TriangleMesh> SimplifyByQuadrics(const TriangleMesh& mesh, int64_t target_faces);

struct QuadricSimplificationOptions {
  // Large clean inputs are simplified as two halves on two threads, then stitched and finished
  // by a serial pass (deterministic; see quadric_simplification.cc). False: always serial.
  bool allow_parallel_split = true;
};
struct QuadricSimplificationStats {
  bool split = false;          // the two-half path was taken
  int64_t cut_edges = 0;       // edges along the cut between the halves
  int64_t stitched_faces = 0;  // faces after stitching, before the final pass
  bool repaired = false;       // the input needed the polygon-soup repair path
};
// The same with options; `stats` (optional) says what was done.
absl::StatusOr<TriangleMesh> SimplifyByQuadrics(const TriangleMesh& mesh, int64_t target_faces,
                                                const QuadricSimplificationOptions& options,
                                                QuadricSimplificationStats* stats = nullptr);

}  // namespace graspd
