// Hierarchies of the bundled meshes, built once per test binary.
#pragma once

#include <string>

#include "core/hierarchy/mesh_hierarchy.h"

namespace graspd::testing {

// The hierarchy of tests/data/meshes/NAME with u coarsening steps to `top_faces` faces.
// Aborts the test binary if the mesh does not load (other suites test loading).
const MeshHierarchy& BundledHierarchy(const std::string& name, int coarsening_steps = 4,
                                      int64_t top_faces = 100);

}  // namespace graspd::testing
