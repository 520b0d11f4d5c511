// Helpers shared by the core/mesh tests.
#pragma once

#include <string>
#include <vector>

#include "core/common/triangle_mesh.h"
#include "core/mesh/mesh_loader.h"
#include "gtest/gtest.h"

namespace graspd::testing {

// tests/data/meshes/<name>.
std::string ReadTestMesh(const std::string& name);

// Loads or fails the current test (returns an empty mesh then).
LoadedMesh LoadOrFail(const std::string& bytes, const LoadMeshOptions& options = {});

// True if a and b have the same multiset of triangles (same orientation, any rotation of the
// vertex order), positions equal within tol (absolute, per coordinate).
::testing::AssertionResult SameTriangles(const TriangleMesh& a, const TriangleMesh& b, double tol);

// assimp::Exporter output (format id as assimp names it: "ply", "plyb", "stl", "stlb", "obj",
// "gltf2", "glb2") for the mesh assimp reads from `obj_bytes`. For "gltf2" the external
// buffer is embedded as a data URI, so the result is one self-contained file.
std::string ExportWithAssimp(const std::string& obj_bytes, const std::string& format_id);

// A hand-written OFF / ascii PLY with the mesh's double coordinates (shortest round trip).
std::string WriteOff(const TriangleMesh& mesh);
std::string WriteAsciiPly(const TriangleMesh& mesh);
// A binary little-endian PLY (float32 positions, uchar/int faces).
std::string WriteBinaryPly(const TriangleMesh& mesh);
// An OBJ with the given vertices and faces (1-based on output).
std::string WriteObj(const TriangleMesh& mesh);

}  // namespace graspd::testing
