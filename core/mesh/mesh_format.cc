#include "core/mesh/mesh_format.h"

#include <cctype>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace graspd {
namespace {

struct FormatName {
  MeshFormat format;
  const char* name;
};

constexpr FormatName kFormatNames[] = {
    {MeshFormat::kObj, "obj"}, {MeshFormat::kPly, "ply"},   {MeshFormat::kStl, "stl"},
    {MeshFormat::kOff, "off"}, {MeshFormat::kGltf, "gltf"}, {MeshFormat::kGlb, "glb"},
};

}  // namespace

absl::StatusOr<MeshFormat> ParseMeshFormat(absl::string_view name) {
  std::string lower = absl::AsciiStrToLower(absl::StripAsciiWhitespace(name));
  if (!lower.empty() && lower.front() == '.') lower.erase(0, 1);
  if (lower.empty() || lower == "auto") return MeshFormat::kAuto;
  for (const FormatName& f : kFormatNames) {
    if (lower == f.name) return f.format;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown mesh format \"", name,
                   "\"; use one of obj, ply, stl, off, gltf, glb, or auto (or leave it empty) "
                   "to let the loader detect it"));
}

std::string MeshFormatName(MeshFormat format) {
  for (const FormatName& f : kFormatNames) {
    if (f.format == format) return f.name;
  }
  return "auto";
}

MeshFormat MeshFormatFromFileName(absl::string_view file_name) {
  const size_t slash = file_name.find_last_of("/\\");
  if (slash != absl::string_view::npos) file_name.remove_prefix(slash + 1);
  const size_t dot = file_name.find_last_of('.');
  if (dot == absl::string_view::npos || dot + 1 >= file_name.size()) return MeshFormat::kAuto;
  const std::string ext = absl::AsciiStrToLower(file_name.substr(dot + 1));
  for (const FormatName& f : kFormatNames) {
    if (ext == f.name) return f.format;
  }
  return MeshFormat::kAuto;
}

}  // namespace graspd
