// Loading a mesh from bytes (never from a path: the service receives uploads): OBJ, PLY, STL and
// OFF with our own readers (core/mesh/io), glTF and GLB with assimp (core/mesh/gltf).
//
//   ASSIGN_OR_RETURN(LoadedMesh loaded, LoadMeshFromBytes(bytes, {.format = MeshFormat::kObj}));
//   const TriangleMesh& mesh_O = loaded.mesh;  // the caller's frame
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/common/triangle_mesh.h"
#include "core/mesh/mesh_format.h"

namespace graspd {

struct LoadMeshOptions {
  MeshFormat format = MeshFormat::kAuto;  // kAuto: detected from the bytes (six formats only)
  int64_t max_faces = 5'000'000;          // larger meshes are rejected (ResourceExhausted)
  // gzip input (detected from the magic bytes 1f 8b) is decompressed first; more than this
  // many decompressed bytes is ResourceExhausted (a zip bomb stops here).
  int64_t max_decompressed_bytes = int64_t{256} << 20;
};

// What the loader changed or found, so callers can tell users.
struct MeshLoadReport {
  int64_t input_vertices = 0;       // before joining: the file's vertex records (STL: 3 a facet)
  int64_t joined_vertices = 0;      // vertices removed by joining identical positions
  int64_t unused_vertices = 0;      // vertices no face references (kept, ignored)
  int64_t degenerate_faces = 0;     // zero-area faces (kept for indexing, never contacts)
  int64_t reoriented_faces = 0;     // faces flipped to make the orientation consistent
  bool flipped_inside_out = false;  // all faces flipped so the mesh bounds a positive volume
  int64_t boundary_edges = 0;       // edges with one face: 0 for a closed mesh
  int64_t non_manifold_edges = 0;   // edges with more than two faces
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
};

struct LoadedMesh {
  TriangleMesh
      mesh;  // caller's frame; face i = i-th triangle in file order after fan triangulation
  MeshLoadReport report;
  // The format the bytes were read as: the one given, or the one detected (never kAuto; a glTF
  // hint on GLB bytes, or the other way round, is the one the bytes are).
  MeshFormat format = MeshFormat::kAuto;
};

// Reads, triangulates, joins identical positions and validates a mesh:
// - InvalidArgument: bytes no reader understands, no faces, a non-finite coordinate, every
//   face degenerate, or an orientation that cannot be made consistent (the message says which);
// - ResourceExhausted: more than options.max_faces triangles.
// - Errors of a reader name the format it read the bytes as, the line (text) or byte offset
//   (binary), and what was expected.
// Precision: OBJ, PLY, STL and OFF coordinates are the file's numbers exactly (decimals parsed
// correctly rounded to double, binary float32/float64 as stored); glTF/GLB carry float32.
absl::StatusOr<LoadedMesh> LoadMeshFromBytes(absl::string_view bytes,
                                             const LoadMeshOptions& options = {});

}  // namespace graspd
