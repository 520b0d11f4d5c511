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

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace graspd {

// Deepest nesting of JSON objects and arrays accepted; real files need fewer than 10.
inline constexpr int kMaxGltfJsonDepth = 64;
// Most primitives accepted: assimp makes a mesh of each (8,000 took 3.4 s under ASan), and
// exporters write a few per material.
inline constexpr size_t kMaxGltfPrimitives = 65536;

// `bytes` is a glTF (JSON) or GLB (binary, magic "glTF") file, version 1 or 2. OK when assimp
// may read it; InvalidArgument naming the problem otherwise, or ResourceExhausted when its
// accessors hold far more than a mesh of `max_faces` triangles needs. A document that is not
// valid JSON is InvalidArgument too.
absl::Status CheckGltfStructure(absl::string_view bytes, int64_t max_faces);

}  // namespace graspd

#endif  // GRASPD_CORE_MESH_GLTF_GLTF_CHECKS_H_
