// The mesh file formats graspd reads, and their names as clients spell them.
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace graspd {

enum class MeshFormat { kAuto, kObj, kPly, kStl, kOff, kGltf, kGlb };

// "obj", "ply", "stl", "off", "gltf", "glb" (any case, optional leading dot) or "" / "auto".
absl::StatusOr<MeshFormat> ParseMeshFormat(absl::string_view name);
// The inverse of ParseMeshFormat ("auto" for kAuto).
std::string MeshFormatName(MeshFormat format);
// Guesses from a file name's extension; kAuto if it has none we know.
MeshFormat MeshFormatFromFileName(absl::string_view file_name);

}  // namespace graspd
