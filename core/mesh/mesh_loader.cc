// Mesh loading, in memory only: our own readers for OBJ, PLY, STL and OFF (core/mesh/io, exact
// decimal parsing, doubles throughout), assimp for glTF and GLB only (core/mesh/gltf). Every
// reader gives a polygon soup; soup_to_mesh.h fans, joins and validates it the same way for all
// six formats, then CGAL makes the orientation consistent (core/cgal/orientation.h). gzip input
// is decompressed first (core/mesh/io/compressed_input.h).
#include "core/mesh/mesh_loader.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <exception>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/cgal/orientation.h"
#include "core/common/status_macros.h"
#include "core/mesh/gltf/gltf_reader.h"
#include "core/mesh/io/compressed_input.h"
#include "core/mesh/io/obj_reader.h"
#include "core/mesh/io/off_reader.h"
#include "core/mesh/io/ply_reader.h"
#include "core/mesh/io/polygon_soup.h"
#include "core/mesh/io/soup_to_mesh.h"
#include "core/mesh/io/stl_reader.h"

namespace graspd {
namespace {

// The rule of core/mesh/io/stl_reader.h: binary exactly when the size is 84 + 50 x the count.
bool IsBinaryStl(absl::string_view bytes) {
  if (bytes.size() < 84) return false;
  uint32_t count;
  std::memcpy(&count, bytes.data() + 80, sizeof(count));
  return uint64_t{84} + uint64_t{50} * count == bytes.size();
}

// Control bytes that no text has, which binary data almost always contains.
bool HasBinaryBytes(absl::string_view bytes) {
  return std::any_of(bytes.begin(), bytes.end(), [](char c) {
    const unsigned char u = static_cast<unsigned char>(c);
    return u < 0x09 || (u >= 0x0e && u < 0x20) || u == 0x7f;
  });
}

// The format of a file uploaded without one, from its bytes; kAuto if it is none of ours.
MeshFormat DetectFormat(absl::string_view bytes) {
  if (IsBinaryStl(bytes)) return MeshFormat::kStl;
  if (absl::StartsWith(bytes, "glTF")) return MeshFormat::kGlb;
  absl::string_view head = bytes.substr(0, 1024);
  if (absl::StartsWith(head, "\xEF\xBB\xBF")) head.remove_prefix(3);  // a UTF-8 BOM
  head = absl::StripLeadingAsciiWhitespace(head);
  if (absl::StartsWith(head, "{")) return MeshFormat::kGltf;
  if (absl::StartsWithIgnoreCase(head, "ply")) return MeshFormat::kPly;
  if (absl::StartsWith(head, "solid")) return MeshFormat::kStl;
  // OFF and its variants (COFF, NOFF, STOFF, 4OFF, ...) name themselves first.
  const absl::string_view first = head.substr(0, head.find_first_of(" \t\r\n#"));
  if (first.size() <= 6 && absl::EndsWithIgnoreCase(first, "off")) return MeshFormat::kOff;
  // OBJ has no magic: a line that starts with one of its statements.
  for (absl::string_view line :
       absl::StrSplit(bytes.substr(0, size_t{1} << 16), absl::ByAnyChar("\r\n"))) {
    if (absl::StartsWith(line, "\xEF\xBB\xBF")) line.remove_prefix(3);
    line = absl::StripLeadingAsciiWhitespace(line);
    const absl::string_view word = line.substr(0, line.find_first_of(" \t"));
    if (word.size() < line.size() &&
        (word == "v" || word == "vt" || word == "vn" || word == "f" || word == "o" || word == "g" ||
         word == "usemtl" || word == "mtllib")) {
      return MeshFormat::kObj;
    }
  }
  return MeshFormat::kAuto;
}

absl::Status UnknownFormatError(absl::string_view bytes) {
  std::string stl_hint;
  // Binary data that none of the formats with a magic number claims: most often a binary STL
  // (which has none) whose triangle count does not match its size.
  if (bytes.size() >= 84 && HasBinaryBytes(bytes.substr(0, 1024))) {
    uint32_t count;
    std::memcpy(&count, bytes.data() + 80, sizeof(count));
    stl_hint = absl::StrCat(
        ". If it is a binary STL, it is truncated or its triangle count is wrong: the count at "
        "byte 80 is ",
        count, ", which needs 84 + 50 x ", count, " = ", uint64_t{84} + uint64_t{50} * count,
        " bytes, and the file has ", bytes.size());
  }
  return absl::InvalidArgumentError(absl::StrCat(
      "could not read the mesh: its bytes (starting \"", absl::CHexEscape(bytes.substr(0, 16)),
      "\") are none of the formats graspd reads: OBJ, PLY, STL, OFF, glTF (buffers embedded as "
      "data URIs) or GLB. Convert the file to one of them; if it is one, give its format",
      stl_hint));
}

absl::StatusOr<PolygonSoup> ReadSoup(absl::string_view bytes, MeshFormat format,
                                     int64_t max_faces) {
  switch (format) {
    case MeshFormat::kObj:
      return ReadObj(bytes);
    case MeshFormat::kPly:
      return ReadPly(bytes);
    case MeshFormat::kStl:
      return ReadStl(bytes);
    case MeshFormat::kOff:
      return ReadOff(bytes);
    case MeshFormat::kGltf:
    case MeshFormat::kGlb:
      return ReadGltf(bytes, format == MeshFormat::kGlb, max_faces);
    case MeshFormat::kAuto:
      break;
  }
  return UnknownFormatError(bytes);
}

// A reader's error, saying which format it was read as and why, so that a client whose bytes
// are in another format than the one it gave (or the one detected) can tell.
absl::Status InFormat(const absl::Status& status, MeshFormat format, bool detected) {
  if (status.code() != absl::StatusCode::kInvalidArgument) return status;
  return absl::InvalidArgumentError(
      absl::StrCat("could not read the mesh as format \"", MeshFormatName(format), "\"",
                   detected ? " (detected from the bytes; no format given)" : " (as given)", ": ",
                   status.message()));
}

// An error about the mesh a reader gave (no triangles, all degenerate, ...), with the format its
// bytes were read as: a file in another format than given can read as an empty one.
absl::Status AsReadIn(const absl::Status& status, MeshFormat format, bool detected) {
  if (status.code() != absl::StatusCode::kInvalidArgument) return status;
  return absl::InvalidArgumentError(absl::StrCat(
      status.message(), " (the bytes were read as ", absl::AsciiStrToUpper(MeshFormatName(format)),
      ", ", detected ? "the format detected from them" : "the format given", ")"));
}

absl::StatusOr<LoadedMesh> Load(absl::string_view bytes, const LoadMeshOptions& options) {
  if (bytes.empty()) {
    return absl::InvalidArgumentError(
        "the mesh file is empty (0 bytes); upload the file's contents");
  }
  // gzip, whatever the format: the bytes inside are read as if uploaded plain. A binary STL is
  // exempt (its 80-byte header is arbitrary and may start with gzip's magic).
  std::string decompressed;
  if (IsGzip(bytes) && !IsBinaryStl(bytes)) {
    ASSIGN_OR_RETURN(decompressed, Gunzip(bytes, options.max_decompressed_bytes));
    if (decompressed.empty()) {
      return absl::InvalidArgumentError(
          "the gzip data decompresses to an empty file (0 bytes); compress the mesh file itself");
    }
    if (IsGzip(decompressed)) {
      return absl::InvalidArgumentError(
          "the gzip data holds gzip data again; compress the mesh file once");
    }
    bytes = decompressed;
  }
  const bool detected = options.format == MeshFormat::kAuto;
  MeshFormat format = detected ? DetectFormat(bytes) : options.format;
  // glTF comes as text or as binary (GLB); a client naming either gets the one its bytes are.
  if (format == MeshFormat::kGltf && absl::StartsWith(bytes, "glTF")) format = MeshFormat::kGlb;
  if (format == MeshFormat::kGlb &&
      absl::StartsWith(absl::StripLeadingAsciiWhitespace(bytes), "{")) {
    format = MeshFormat::kGltf;
  }
  if (format == MeshFormat::kAuto) return UnknownFormatError(bytes);

  absl::StatusOr<PolygonSoup> soup = ReadSoup(bytes, format, options.max_faces);
  if (!soup.ok()) return InFormat(soup.status(), format, detected);
  absl::StatusOr<SoupMesh> joined_or = MeshFromPolygonSoup(*soup, {.max_faces = options.max_faces});
  if (!joined_or.ok()) return AsReadIn(joined_or.status(), format, detected);
  SoupMesh& joined = *joined_or;
  soup = PolygonSoup();  // the soup's memory is not needed for orientation

  LoadedMesh loaded;
  loaded.format = format;
  loaded.mesh = std::move(joined.mesh);
  loaded.report.input_vertices = joined.input_vertices;
  loaded.report.joined_vertices = joined.joined_vertices;
  loaded.report.unused_vertices = joined.unused_vertices;
  loaded.report.degenerate_faces = joined.degenerate_faces;
  OrientationRepair repair;
  RETURN_IF_ERROR(OrientConsistently(loaded.mesh, &repair));
  loaded.report.reoriented_faces = repair.reoriented_faces;
  loaded.report.flipped_inside_out = repair.flipped_inside_out;
  loaded.report.boundary_edges = repair.boundary_edges;
  loaded.report.non_manifold_edges = repair.non_manifold_edges;
  return loaded;
}

}  // namespace

absl::StatusOr<LoadedMesh> LoadMeshFromBytes(absl::string_view bytes,
                                             const LoadMeshOptions& options) {
  try {
    return Load(bytes, options);
  } catch (const std::bad_alloc&) {
    return absl::ResourceExhaustedError(
        "the mesh file declares more data than can be held in memory; check its element counts");
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("could not read the mesh: ", e.what()));
  }
}

}  // namespace graspd
