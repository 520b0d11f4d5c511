// glTF 2 / 1 (JSON, buffers embedded as data URIs) and GLB (binary), read with assimp into the
// polygon soup every reader of core/mesh/io produces.
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/mesh/io/polygon_soup.h"

namespace graspd {

// `binary`: the bytes are GLB (else glTF JSON). The document passes CheckGltfStructure and its
// data URIs must be whole base64 before assimp sees it; assimp may open no file (external
// buffers fail). Each mesh instance of the node tree (depth first, children in order) adds its
// vertices, moved by the node's transform (in double), and its polygons untriangulated; float32
// positions are kept exactly. InvalidArgument names what is wrong (an index past its
// primitive's vertices names the mesh, the primitive and the accessors); ResourceExhausted as
// CheckGltfStructure says.
absl::StatusOr<PolygonSoup> ReadGltf(absl::string_view bytes, bool binary, int64_t max_faces);

}  // namespace graspd
