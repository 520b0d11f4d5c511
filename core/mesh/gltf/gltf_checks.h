// Checks of a glTF (or GLB) upload's JSON that keep inputs assimp 5.2 mishandles away from it.
//
// assimp's glTF readers trust the document's structure: they recurse once per JSON nesting
// level (stack overflow), overflow a heap buffer on sparse accessors, instantiate a node once
// per path to it (nodes that share children blow up exponentially: 30 nodes made it allocate
// more than 4 GB), and copy an accessor's data into every primitive that names it (a few bytes
// of JSON per copy). A document passes only if its node graph is a set of disjoint trees, as
// the glTF specification requires, and what assimp would copy fits a budget set by max_faces.
#ifndef GRASPD_CORE_MESH_GLTF_GLTF_CHECKS_H_
#define GRASPD_CORE_MESH_GLTF_GLTF_CHECKS_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace graspd {

// Deepest nesting of JSON objects and arrays accepted; real files need fewer than 10.
inline constexpr int kMaxGltfJsonDepth = 64;
// Most primitives accepted: assimp makes a mesh of each (8,000 took 3.4 s under ASan), and
// exporters write a few per material.
inline constexpr size_t kMaxGltfPrimitives = 65536;

// What one primitive of a glTF 2 document should give, from its JSON alone: assimp 5.2 drops a
// triangle with an index past the vertex count silently, and comparing what it gave with this
// is how the reader notices (core/mesh/gltf/gltf_reader.cc).
struct GltfPrimitiveFaces {
  std::string mesh;               // the mesh's index
  size_t primitive = 0;           // the primitive's index in its mesh
  std::string indices_accessor;   // empty when the primitive has no indices
  std::string position_accessor;  // empty when it has no POSITION attribute
  uint64_t vertices = 0;          // the POSITION accessor's count
  uint64_t triangles = 0;         // what the indices (or vertices) make in its mode
  bool triangle_mode = false;     // mode TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN (4, 5, 6)
};

// `bytes` is a glTF (JSON) or GLB (binary, magic "glTF") file, version 1 or 2. OK when assimp
// may read it; InvalidArgument naming the problem otherwise, or ResourceExhausted when its
// accessors hold far more than a mesh of `max_faces` triangles needs. A document that is not
// valid JSON is InvalidArgument too. `primitives`, when given, receives every primitive of a
// version 2 document in document order (mesh by mesh), the order in which assimp makes a mesh
// of each; it is left empty for version 1.
absl::Status CheckGltfStructure(absl::string_view bytes, int64_t max_faces,
                                std::vector<GltfPrimitiveFaces>* primitives = nullptr);

}  // namespace graspd

#endif  // GRASPD_CORE_MESH_GLTF_GLTF_CHECKS_H_
