// Garland-Heckbert quadric edge collapse on plain arrays: the hierarchy's level simplifier
// (Sec. IV-B, Eq. 3), several times faster than CGAL's Surface_mesh_simplification with the
// same plane quadrics, placement and validity rules (see edge_collapse.cc).
#pragma once

#include <atomic>
#include <cstdint>

#include "absl/status/statusor.h"
#include "core/common/triangle_mesh.h"

namespace graspd {

struct EdgeCollapseStats {
  int passes = 0;               // rounds of independent collapses
  int64_t collapses = 0;        // edges collapsed
  int64_t locked_vertices = 0;  // vertices never moved (non-manifold neighbourhoods), first pass
};

struct EdgeCollapseOptions {
  // While *second_core_free is true (read before each part of a pass), a pass on a large mesh
  // splits its vertex scans and edge costs between this thread and a second one. The result is
  // the same either way. Null: one thread.
  const std::atomic<bool>* second_core_free = nullptr;
};

// Collapses edges of `mesh` by the Garland-Heckbert quadric error metric until it has at most
// `target_faces` faces (target or target - 1) or no valid collapse is left (then it returns
// more faces; the caller decides). Zero-area input faces are dropped; the result is compact
// (vertices in order of first use), oriented as the input, and every collapse kept it an
// oriented 2-manifold. Deterministic: the same doubles give the same mesh.
// InvalidArgument if target_faces < 4 or an index is out of range; FailedPrecondition if the
// input is not an oriented edge-manifold (a directed edge used twice): the CGAL simplifier
// repairs such inputs.
absl::StatusOr<TriangleMesh> SimplifyByEdgeCollapse(const TriangleMesh& mesh, int64_t target_faces,
                                                    EdgeCollapseStats* stats = nullptr,
                                                    const EdgeCollapseOptions& options = {});

}  // namespace graspd
