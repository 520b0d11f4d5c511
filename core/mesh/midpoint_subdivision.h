// Splitting every triangle into four at its edge midpoints: bigger meshes of the same shape,
// for scaling benchmarks and tests.
#pragma once

#include "core/common/triangle_mesh.h"

namespace graspd {

// Edge midpoints are shared between the two faces of an edge, so a closed mesh stays closed.
// Face i becomes faces 4i..4i+3 (three corners, then the middle), orientation kept.
TriangleMesh SubdivideMidpoint(const TriangleMesh& mesh);

}  // namespace graspd
