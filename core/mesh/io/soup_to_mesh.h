// From a reader's polygon soup to the TriangleMesh the rest of core/ uses: the step after
// parsing that every format shares (the loader, core/mesh/mesh_loader.cc, runs it for every
// format).
//
//   ASSIGN_OR_RETURN(PolygonSoup soup, ReadObj(bytes));
//   ASSIGN_OR_RETURN(SoupMesh joined, MeshFromPolygonSoup(soup, {.max_faces = 1'000'000}));
//
// Orientation repair (core/cgal/orientation.h) and edge counts come after this, in the loader.
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "core/common/triangle_mesh.h"
#include "core/mesh/io/polygon_soup.h"

namespace graspd {

struct SoupMeshOptions {
  int64_t max_faces = 5'000'000;  // more triangles: ResourceExhausted, before any is made
};

struct SoupMesh {
  TriangleMesh mesh;
  int64_t input_vertices = 0;    // soup.vertices.size()
  int64_t joined_vertices = 0;   // input_vertices - mesh.num_vertices()
  int64_t unused_vertices = 0;   // mesh vertices no face uses (kept, so indices stay stable)
  int64_t degenerate_faces = 0;  // zero-area triangles (kept for indexing)
};

// - Triangles: polygon a0 .. a(n-1) becomes (a0,a1,a2), (a0,a2,a3), ... in file order (the
//   convention of tests/data/README.md); polygons of fewer than 3 corners give none.
// - Vertices: identical positions are joined (exact double equality, -0 == +0; STL repeats every
//   shared corner). Mesh vertex k is the k-th distinct position in soup order, unused ones
//   included, so for OBJ it is the k-th `v` record when no two records coincide.
// - InvalidArgument: no triangles; a non-finite coordinate or one beyond +-1e15 (squared
//   distances lose all precision there); every triangle degenerate. ResourceExhausted: more
//   than options.max_faces triangles.
// @pre every corner indexes soup.vertices (the readers guarantee it)
absl::StatusOr<SoupMesh> MeshFromPolygonSoup(const PolygonSoup& soup,
                                             const SoupMeshOptions& options = {});

}  // namespace graspd
