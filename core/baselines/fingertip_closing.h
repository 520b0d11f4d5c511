// Baseline of Sec. V-F: automatic fingertip closing. Each contact of a start grasp defines an
// approach line (through its point, along its inward normal); a virtual fingertip starts
// outside the object on that line and moves along it until it first touches the input mesh,
// where the contact point and normal are recorded.
#pragma once

#include <vector>

#include "absl/status/statusor.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/search/multilevel_solver.h"
#include "core/search/solver_parameters.h"

namespace graspd {

struct FingertipResult {
  // On level 0: faces are the touched faces, contacts the touch points (not midpoints).
  GraspReport grasp;
  int missed_contacts = 0;  // approach lines that never touched the mesh (kept at their start)
};

// `start` are faces of level `start_level`. InvalidArgument for bad faces.
absl::StatusOr<FingertipResult> CloseFingertips(const MeshHierarchy& hierarchy,
                                                const SolverParameters& params, int start_level,
                                                const GraspFaces& start);

}  // namespace graspd
