// Meshes for the hierarchy tests: a minimal OBJ reader (v and f lines only, as the reference
// convention of tests/data/README.md; independent of the production loader) and synthetic
// closed / open meshes.
#pragma once

#include <string>

#include "core/common/triangle_mesh.h"
#include "core/mesh/midpoint_subdivision.h"

namespace graspd::testing {

// Parses `v` and `f` lines; face tokens i, i/t, i//n, i/t/n, negative i relative; polygons are
// fan-triangulated. No joining, no validation beyond index range (aborts on a bad file).
TriangleMesh ParseObjForTest(const std::string& text);
// ParseObjForTest of tests/data/meshes/<name>.
TriangleMesh LoadTestMesh(const std::string& name);

// A regular octahedron (6 vertices, 8 faces), outward CCW.
TriangleMesh Octahedron();
// An icosahedron subdivided `levels` times (20 * 4^levels faces), projected on the unit
// sphere of `radius` about the origin. Outward CCW.
TriangleMesh Icosphere(int levels, double radius = 1.0);
// A torus with `nu` x `nv` quads split into 2 triangles each. Outward CCW.
TriangleMesh Torus(int nu, int nv, double major = 1.0, double minor = 0.35);

// 6 x signed volume against the origin; positive for a closed outward-oriented mesh.
double SignedVolume6(const TriangleMesh& mesh);
// Number of undirected edges used by exactly one face.
int CountBoundaryEdges(const TriangleMesh& mesh);
// True if every directed edge occurs at most once and every undirected edge has <= 2 faces
// (consistently oriented, edge-manifold).
bool ConsistentlyOriented(const TriangleMesh& mesh);

}  // namespace graspd::testing
