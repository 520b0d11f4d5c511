// Mesh loading with assimp, in memory only.
//
// What assimp 5.2 does and what we do about it (checked on Debian's libassimp 5.2.5):
// - Triangulation: aiProcess_Triangulate does not follow the fan rule of SPEC.md. A convex quad
//   becomes (a0,a1,a2),(a0,a2,a3), but a concave quad is fanned from its concave corner and
//   larger polygons are ear-clipped (a pentagon a0..a4 gave (a4,a0,a1),(a3,a4,a1),(a4,a3,a2)).
//   So we read the polygons untriangulated and fan them ourselves: (a0,a1,a2),(a0,a2,a3),...
// - Face order: the OBJ importer splits a file into one aiMesh per object/group/material, and
//   revisiting an `o` name or a material puts later faces into earlier meshes (faces 1..9 of a
//   file came back as 1 2 6 3 4 5 7 8 9). For OBJ we therefore hand assimp the bytes without
//   the statements that only group faces (o, g, s, usemtl, usemap, mtllib, maplib, and the
//   non-triangle elements l, p), so it builds a single mesh in file order. Other formats come
//   back as aiMeshes placed by the node tree; we walk the tree depth-first (children in order)
//   and apply each node's transform.
// - Unused vertices: the OBJ importer only emits vertices that some face uses (one copy per
//   face corner). To keep every `v` record we append one point element `p i` per vertex; the
//   points give the vertices in file order, and are not faces.
// - Joining: vertices are joined by exact equality of their (double) positions, with a hash.
// - Precision: Debian's assimp is built with ai_real = float, and its text parser
//   (fast_atoreal_move) is not even correctly rounded: it adds the float of the fraction to the
//   float of the integer part, so many coordinates with an integer part come back one ulp off
//   the nearest float (894 of fandisk's 19,425). And fandisk has decimals such as 16.104799
//   that no float tells apart from 16.1048. So:
//   * OBJ: we read the numbers of each `v` record ourselves (std::from_chars, exact) and use them
//     wherever assimp's float for that record agrees within 2 ulps (a guard against reading a
//     record differently); face corners find their record by their float position. This is
//     exact for any number of digits. (Two records that differ only below float precision share
//     a float; corners then take the first such record, an error below float precision.)
//   * ascii PLY, ascii STL, OFF: among the float assimp gave and its neighbours up to 2 ulps
//     away we take the one whose shortest round-trip decimal (std::to_chars(float)) has the
//     fewest significant digits (the nearest on ties) and parse that decimal as a double. A
//     decimal with at most 6 significant digits is the only one that short within 2 ulps, so it
//     is recovered exactly; longer decimals come back within ~2 float ulps.
//   * Binary formats (binary STL/PLY, glTF, GLB) carry float32, which we keep exactly.
// - Files: we install an IOSystem that opens nothing, so `mtllib`, external glTF buffers and the
//   like fail instead of reading the server's file system.
#include "core/mesh/mesh_loader.h"

#include <assimp/BaseImporter.h>
#include <assimp/config.h>
#include <assimp/importerdesc.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <new>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/cgal/orientation.h"
#include "core/common/status_macros.h"
#include "core/mesh/gltf_checks.h"

namespace graspd {
namespace {

// Lets assimp read the in-memory file and nothing else.
class NoFileSystem : public Assimp::IOSystem {
 public:
  bool Exists(const char*) const override { return false; }
  char getOsSeparator() const override { return '/'; }
  Assimp::IOStream* Open(const char*, const char*) override { return nullptr; }
  void Close(Assimp::IOStream* stream) override { delete stream; }
};

// ---------------------------------------------------------------------------------------------
// Precision restoration.

int SignificantDigits(float f) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), f);
  int first = -1, last = -1, pos = 0;
  for (const char* p = buf; p < r.ptr && *p != 'e' && *p != 'E'; ++p) {
    if (*p < '0' || *p > '9') continue;
    if (*p != '0') {
      if (first < 0) first = pos;
      last = pos;
    }
    ++pos;
  }
  return first < 0 ? 0 : last - first + 1;
}

double ShortestDecimalAsDouble(float f) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), f);
  double d = f;
  std::from_chars(buf, r.ptr, d);
  return d;
}

double RestoreDecimal(float f) {
  if (!std::isfinite(f)) return f;
  float best = f;
  int best_digits = SignificantDigits(f);
  if (best_digits > 6) {
    float down = f, up = f;
    for (int step = 1; step <= 2; ++step) {
      down = std::nextafter(down, -std::numeric_limits<float>::infinity());
      up = std::nextafter(up, std::numeric_limits<float>::infinity());
      for (float c : {down, up}) {
        if (!std::isfinite(c)) continue;
        const int d = SignificantDigits(c);
        if (d < best_digits) {
          best = c;
          best_digits = d;
        }
      }
    }
  }
  return ShortestDecimalAsDouble(best);
}

class DecimalRestorer {
 public:
  double operator()(float f) {
    uint32_t bits;
    std::memcpy(&bits, &f, sizeof(bits));
    auto [it, inserted] = cache_.try_emplace(bits, 0.0);
    if (inserted) it->second = RestoreDecimal(f);
    return it->second;
  }

 private:
  std::unordered_map<uint32_t, double> cache_;
};

// ---------------------------------------------------------------------------------------------
// Formats.

bool IsBinaryStl(absl::string_view bytes) {  // assimp's own test (STLLoader.cpp)
  if (bytes.size() < 84) return false;
  uint32_t count;
  std::memcpy(&count, bytes.data() + 80, sizeof(count));
  return static_cast<uint32_t>(count * 50u + 84u) == bytes.size();
}

bool IsAsciiPly(absl::string_view bytes) {
  const absl::string_view head = bytes.substr(0, 4096);
  const size_t pos = head.find("format");
  if (pos == absl::string_view::npos) return false;
  return absl::StripLeadingAsciiWhitespace(head.substr(pos + 6)).substr(0, 5) == "ascii";
}

bool IsTextEncoded(MeshFormat format, absl::string_view bytes) {
  switch (format) {
    case MeshFormat::kObj:
    case MeshFormat::kOff:
      return true;
    case MeshFormat::kStl:
      return !IsBinaryStl(bytes);
    case MeshFormat::kPly:
      return IsAsciiPly(bytes);
    default:
      return false;
  }
}

// The format of a file uploaded without one, from its bytes; kAuto if it is none of ours. We
// decide this ourselves instead of letting assimp sniff: its detection runs the signature checks
// of some 40 importers, whose parsers read hostile input unguarded (see KeepOnlyImportersFor).
MeshFormat DetectFormat(absl::string_view bytes) {
  if (IsBinaryStl(bytes)) return MeshFormat::kStl;
  if (absl::StartsWith(bytes, "glTF")) return MeshFormat::kGlb;
  const absl::string_view head = absl::StripLeadingAsciiWhitespace(bytes.substr(0, 1024));
  if (absl::StartsWith(head, "{")) return MeshFormat::kGltf;
  if (absl::StartsWithIgnoreCase(head, "ply")) return MeshFormat::kPly;
  if (absl::StartsWith(head, "solid")) return MeshFormat::kStl;
  // OFF and its variants (COFF, NOFF, STOFF, 4OFF, ...) name themselves first.
  const absl::string_view first = head.substr(0, head.find_first_of(" \t\r\n#"));
  if (first.size() <= 6 && absl::EndsWithIgnoreCase(first, "off")) return MeshFormat::kOff;
  // OBJ has no magic: a line that starts with one of its statements.
  for (absl::string_view line : absl::StrSplit(bytes.substr(0, size_t{1} << 16), '\n')) {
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
  return absl::InvalidArgumentError(absl::StrCat(
      "could not read the mesh: its bytes (starting \"", absl::CHexEscape(bytes.substr(0, 16)),
      "\") are none of the formats graspd reads: OBJ, PLY, STL, OFF, glTF (buffers embedded as "
      "data URIs) or GLB. Convert the file to one of them; if it is one, give its format"));
}

// The first three numbers of a `v` record, exactly as the file writes them (NaN if unreadable).
Vec3 ParseVertexRecord(absl::string_view rest) {
  Vec3 p = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  int k = 0;
  size_t i = 0;
  while (k < 3) {
    while (i < rest.size() && absl::ascii_isspace(static_cast<unsigned char>(rest[i]))) ++i;
    size_t j = i;
    while (j < rest.size() && !absl::ascii_isspace(static_cast<unsigned char>(rest[j]))) ++j;
    if (j == i) break;
    const char* first = rest.data() + i;
    if (*first == '+') ++first;  // from_chars does not take a leading '+'
    double x = 0;
    const auto r = std::from_chars(first, rest.data() + j, x);
    if (r.ec != std::errc() || r.ptr != rest.data() + j) break;
    p[k++] = x;
    i = j;
  }
  return k == 3 ? p : Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
}

// The OBJ as we hand it to assimp (see the top of this file); also reads the `v` records'
// coordinates exactly.
//
// Only the statements of a polygon mesh reach assimp, one per line, in plain text. Its parser
// picks a statement by the first letter and also ends a line at NUL, '\r' or '\f', so anything
// else could still act: "ou 0", or "o 4" after a NUL inside an `f` line, opened an object,
// which after a one-corner face made assimp leak its mesh (tests/fuzz/mesh_upload_fuzzer).
// Objects, groups, materials, lines and points do not matter to a grasp anyway.
absl::StatusOr<std::string> PrepareObj(absl::string_view bytes, std::vector<Vec3>* records) {
  std::string out;
  out.reserve(bytes.size() + 16);
  records->clear();
  int64_t nv = 0;
  int64_t line_number = 0;
  size_t start = 0;
  std::string joined;  // a statement continued over lines ending in a backslash
  while (start < bytes.size()) {
    // Lines end at "\n", "\r\n" or "\r".
    size_t end = bytes.find_first_of("\r\n", start);
    if (end == absl::string_view::npos) end = bytes.size();
    absl::string_view line = bytes.substr(start, end - start);
    start = end + (bytes.substr(end, 2) == "\r\n" ? 2 : 1);
    ++line_number;
    if (absl::EndsWith(line, "\\")) {  // continued on the next line
      joined.append(line.data(), line.size() - 1);
      joined.push_back(' ');
      if (start < bytes.size()) continue;
      line = {};
    }
    if (!joined.empty()) {
      joined.append(line.data(), line.size());
      line = joined;
    }
    const absl::string_view body = absl::StripLeadingAsciiWhitespace(line);
    size_t tok_end = 0;
    while (tok_end < body.size() && !absl::ascii_isspace(static_cast<unsigned char>(body[tok_end])))
      ++tok_end;
    const absl::string_view token = body.substr(0, tok_end);
    if (token == "v" || token == "vt" || token == "vn" || token == "f") {
      for (size_t i = 0; i < body.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(body[i]);
        if ((c < 0x20 && c != '\t') || c > 0x7e) {
          return absl::InvalidArgumentError(absl::StrCat(
              "line ", line_number, " of the OBJ (a `", token, "` statement) has the byte 0x",
              absl::Hex(c, absl::kZeroPad2), " at column ", i + 1,
              "; OBJ geometry is plain text: fix or re-export the file"));
        }
      }
      if (token == "v") {
        ++nv;
        records->push_back(ParseVertexRecord(body.substr(tok_end)));
      }
      // Without its indentation: assimp skips an indented statement, so an indented `v` would
      // shift every `p` we append by one.
      out.append(body.data(), body.size());
    }
    out.push_back('\n');
    joined.clear();
  }
  for (int64_t i = 1; i <= nv; ++i) absl::StrAppend(&out, "p ", i, "\n");
  return out;
}

const char* AssimpHint(MeshFormat format) {
  switch (format) {
    case MeshFormat::kObj:
      return "obj";
    case MeshFormat::kPly:
      return "ply";
    case MeshFormat::kStl:
      return "stl";
    case MeshFormat::kOff:
      return "off";
    case MeshFormat::kGltf:
      return "gltf";
    case MeshFormat::kGlb:
      return "glb";
    case MeshFormat::kAuto:
      break;
  }
  return "";
}

// Leaves `importer` only the importers that claim `extension`. Otherwise, when those refuse
// the bytes (two importers claim glTF, and each checks the content first), assimp goes on to
// sniff them with every other importer it has: an upload hinted as glTF that started with "OFF"
// reached the OFF reader, which allocated 32 GB for the face count it declared
// (tests/fuzz/mesh_upload_fuzzer). Now only the parsers we guard ever see an upload.
void KeepOnlyImportersFor(Assimp::Importer& importer, absl::string_view extension) {
  std::vector<Assimp::BaseImporter*> others;
  for (size_t i = 0; i < importer.GetImporterCount(); ++i) {
    const aiImporterDesc* desc = importer.GetImporterInfo(i);
    const std::vector<std::string> extensions = absl::StrSplit(
        absl::AsciiStrToLower(
            desc != nullptr && desc->mFileExtensions != nullptr ? desc->mFileExtensions : ""),
        ' ', absl::SkipEmpty());
    if (std::find(extensions.begin(), extensions.end(), extension) == extensions.end()) {
      others.push_back(importer.GetImporter(i));
    }
  }
  for (Assimp::BaseImporter* other : others) {
    importer.UnregisterLoader(other);
    delete other;  // unregistering hands the importer back to us
  }
}

const aiScene* Read(Assimp::Importer& importer, absl::string_view bytes, const char* hint) {
  KeepOnlyImportersFor(importer, hint);
  importer.SetIOHandler(new NoFileSystem);  // owned by the importer
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
  // No post-processing: we triangulate, join and validate ourselves (see the top of the file).
  return importer.ReadFileFromMemory(bytes.data(), bytes.size(), 0u, hint);
}

absl::Status ImportError(const Assimp::Importer& importer, MeshFormat format, bool detected) {
  return absl::InvalidArgumentError(absl::StrCat(
      "could not read the mesh: assimp failed with format \"", MeshFormatName(format), "\"",
      detected ? " (detected from the bytes; no format given)" : "", ": ",
      importer.GetErrorString(),
      ". Upload a complete OBJ, PLY, STL, OFF, glTF (buffers embedded as data URIs) or GLB "
      "file, and give the right format (or none to let the loader detect it)"));
}

// ---------------------------------------------------------------------------------------------
// Collecting the scene.

struct Instance {
  const aiMesh* mesh;
  aiMatrix4x4 transform;
  bool identity;
};

void CollectInstances(const aiScene& scene, const aiNode* node, const aiMatrix4x4& parent,
                      int depth, std::vector<Instance>* out) {
  if (node == nullptr || depth > 1000) return;
  const aiMatrix4x4 global = parent * node->mTransformation;
  const bool identity = global.IsIdentity();
  for (unsigned i = 0; i < node->mNumMeshes; ++i) {
    const unsigned m = node->mMeshes[i];
    if (m < scene.mNumMeshes && scene.mMeshes[m] != nullptr) {
      out->push_back({scene.mMeshes[m], global, identity});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) {
    CollectInstances(scene, node->mChildren[c], global, depth + 1, out);
  }
}

struct PositionHash {
  size_t operator()(const std::array<uint64_t, 3>& k) const {
    uint64_t h = 0x9E3779B97F4A7C15ull;
    for (uint64_t x : k) {
      h ^= x + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
      h *= 0xBF58476D1CE4E5B9ull;
    }
    return static_cast<size_t>(h ^ (h >> 31));
  }
};

std::array<uint32_t, 3> FloatKey(const aiVector3D& p) {
  std::array<uint32_t, 3> k;
  std::memcpy(&k[0], &p.x, 4);
  std::memcpy(&k[1], &p.y, 4);
  std::memcpy(&k[2], &p.z, 4);
  return k;
}

struct FloatPositionHash {
  size_t operator()(const std::array<uint32_t, 3>& k) const {
    return PositionHash()({k[0], k[1], k[2]});
  }
};

// Whether assimp's float x is (about) the float of the file's decimal d: at most 2 ulps apart,
// as assimp's parser is not correctly rounded. Guards against reading a record differently.
bool SameFloat(double d, float x) {
  const float f = static_cast<float>(d);
  if (std::isnan(f) || std::isnan(x)) return std::isnan(f) && std::isnan(x);
  if (f == x) return true;
  if (!std::isfinite(f) || !std::isfinite(x) || std::signbit(f) != std::signbit(x)) return false;
  int32_t a, b;
  std::memcpy(&a, &f, 4);
  std::memcpy(&b, &x, 4);
  return std::abs(static_cast<int64_t>(a) - b) <= 2;
}

bool SameFloats(const Vec3& d, const aiVector3D& x) {
  return SameFloat(d.x(), x.x) && SameFloat(d.y(), x.y) && SameFloat(d.z(), x.z);
}

std::array<uint64_t, 3> PositionKey(const Vec3& p) {
  std::array<uint64_t, 3> k;
  for (int i = 0; i < 3; ++i) {
    const double x = p[i] == 0.0 ? 0.0 : p[i];  // -0 and +0 are the same position
    std::memcpy(&k[i], &x, sizeof(double));
  }
  return k;
}

absl::Status NoTrianglesError() {
  return absl::InvalidArgumentError(
      "the file has no triangles; it must contain faces (polygons of at least three "
      "vertices), not only points or lines. If it is not in the format given, give the right "
      "one or none");
}

// obj_records: for OBJ, the exact coordinates of its `v` records (PrepareObj), else null.
absl::StatusOr<LoadedMesh> BuildMesh(const aiScene& scene, bool restore_decimals,
                                     const std::vector<Vec3>* obj_records,
                                     const LoadMeshOptions& options) {
  std::vector<Instance> instances;
  if (scene.mRootNode != nullptr) {
    CollectInstances(scene, scene.mRootNode, aiMatrix4x4(), 0, &instances);
  } else {
    for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
      if (scene.mMeshes[m] != nullptr) instances.push_back({scene.mMeshes[m], aiMatrix4x4(), true});
    }
  }

  // Count triangles first, validating indices, so that huge meshes are refused early.
  int64_t triangles = 0;
  for (const Instance& in : instances) {
    const aiMesh& m = *in.mesh;
    if (m.mNumFaces > 0 && (m.mFaces == nullptr || m.mVertices == nullptr)) {
      return absl::InvalidArgumentError("the importer returned a mesh without vertex data");
    }
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      if (face.mNumIndices > 0 && face.mIndices == nullptr) {
        return absl::InvalidArgumentError("the importer returned a face without indices");
      }
      for (unsigned k = 0; k < face.mNumIndices; ++k) {
        if (face.mIndices[k] >= m.mNumVertices) {
          return absl::InvalidArgumentError(absl::StrCat(
              "a face refers to vertex ", face.mIndices[k], " but its mesh has only ",
              m.mNumVertices, " vertices; the file's element counts or indices are wrong"));
        }
      }
      if (face.mNumIndices >= 3) triangles += face.mNumIndices - 2;
    }
  }
  if (triangles == 0) return NoTrianglesError();
  if (triangles > options.max_faces) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the mesh has ", triangles, " triangles, more than the limit of ",
                     options.max_faces, "; simplify it before uploading"));
  }

  LoadedMesh out;
  TriangleMesh& mesh = out.mesh;
  DecimalRestorer restore;
  // OBJ: the exact `v` record behind each float position assimp delivered (see the top).
  std::unordered_map<std::array<uint32_t, 3>, Vec3, FloatPositionHash> obj_exact;
  auto position = [&](const Instance& in, unsigned v) -> Vec3 {
    const aiVector3D& p = in.mesh->mVertices[v];
    if (in.identity) {
      if (obj_records != nullptr) {
        auto it = obj_exact.find(FloatKey(p));
        if (it != obj_exact.end()) return it->second;
      }
      if (restore_decimals) return Vec3(restore(p.x), restore(p.y), restore(p.z));
      return Vec3(p.x, p.y, p.z);
    }
    const aiMatrix4x4& t = in.transform;
    const double x = p.x, y = p.y, z = p.z;
    return Vec3(t.a1 * x + t.a2 * y + t.a3 * z + t.a4, t.b1 * x + t.b2 * y + t.b3 * z + t.b4,
                t.c1 * x + t.c2 * y + t.c3 * z + t.c4);
  };
  std::unordered_map<std::array<uint64_t, 3>, int32_t, PositionHash> ids;
  auto add = [&](const Vec3& p) -> int32_t {
    auto [it, inserted] =
        ids.try_emplace(PositionKey(p), static_cast<int32_t>(mesh.vertices.size()));
    if (inserted) mesh.vertices.push_back(p);
    return it->second;
  };
  // Per instance, the joined id of each of its vertices.
  std::vector<std::vector<int32_t>> local(instances.size());
  int64_t delivered = 0;
  if (obj_records != nullptr) {
    // The appended `p i` elements are the only points: the k-th is the k-th `v` record.
    size_t k = 0;
    for (size_t i = 0; i < instances.size(); ++i) {
      const Instance& in = instances[i];
      local[i].assign(in.mesh->mNumVertices, -1);
      for (unsigned f = 0; f < in.mesh->mNumFaces; ++f) {
        const aiFace& face = in.mesh->mFaces[f];
        if (face.mNumIndices != 1) continue;
        const unsigned v = face.mIndices[0];
        const aiVector3D& p = in.mesh->mVertices[v];
        Vec3 exact;
        if (in.identity && k < obj_records->size() && SameFloats((*obj_records)[k], p)) {
          exact = (*obj_records)[k];
        } else {
          exact = position(in, v);
        }
        ++k;
        if (in.identity) obj_exact.try_emplace(FloatKey(p), exact);
        local[i][v] = add(exact);
      }
    }
    delivered = static_cast<int64_t>(k);
  }
  for (size_t i = 0; i < instances.size(); ++i) {
    const Instance& in = instances[i];
    local[i].resize(in.mesh->mNumVertices, -1);
    for (unsigned v = 0; v < in.mesh->mNumVertices; ++v) {
      if (local[i][v] >= 0) continue;
      local[i][v] = add(position(in, v));
      if (obj_records == nullptr) ++delivered;  // OBJ corner copies are not vertex records
    }
  }
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!mesh.vertices[v].allFinite()) {
      const Vec3& p = mesh.vertices[v];
      return absl::InvalidArgumentError(absl::StrCat(
          "vertex ", v, " (0-based, in file order) has a non-finite coordinate (", p.x(), ", ",
          p.y(), ", ", p.z(), "); every coordinate must be a finite number"));
    }
    // Beyond this, squared distances and cross products of the geometry lose all precision or
    // overflow (1e300 made every face look degenerate): say so instead of a misleading error.
    constexpr double kMaxCoordinate = 1e15;
    if (mesh.vertices[v].cwiseAbs().maxCoeff() > kMaxCoordinate) {
      const Vec3& p = mesh.vertices[v];
      return absl::InvalidArgumentError(absl::StrCat(
          "vertex ", v, " (0-based, in file order) has a coordinate beyond +-1e15 (", p.x(), ", ",
          p.y(), ", ", p.z(), "); rescale the mesh (any unit works: the planner normalises it)"));
    }
  }

  mesh.faces.reserve(static_cast<size_t>(triangles));
  for (size_t i = 0; i < instances.size(); ++i) {
    const aiMesh& m = *instances[i].mesh;
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      for (unsigned k = 1; k + 1 < face.mNumIndices; ++k) {  // fan: (a0, ak, ak+1)
        mesh.faces.push_back({local[i][face.mIndices[0]], local[i][face.mIndices[k]],
                              local[i][face.mIndices[k + 1]]});
      }
    }
  }

  MeshLoadReport& report = out.report;
  report.input_vertices = delivered;
  report.joined_vertices = delivered - static_cast<int64_t>(mesh.vertices.size());
  std::vector<char> used(mesh.vertices.size(), 0);
  for (const auto& f : mesh.faces) {
    for (int32_t v : f) used[v] = 1;
    const Vec3 n = (mesh.vertices[f[1]] - mesh.vertices[f[0]])
                       .cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
    if (n.squaredNorm() == 0.0 || !std::isfinite(n.squaredNorm())) ++report.degenerate_faces;
  }
  for (char u : used) report.unused_vertices += u ? 0 : 1;
  if (report.degenerate_faces == mesh.num_faces()) {
    // The extent tells a flat or collapsed mesh from one too small for float precision.
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = -lo;
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
      if (!used[v]) continue;
      lo = lo.cwiseMin(mesh.vertices[v]);
      hi = hi.cwiseMax(mesh.vertices[v]);
    }
    const Vec3 span = hi - lo;
    return absl::InvalidArgumentError(absl::StrCat(
        "all ", mesh.num_faces(),
        " faces are degenerate (zero area: repeated or collinear vertices); the mesh has no "
        "surface to grasp (its used vertices span ",
        span.x(), " x ", span.y(), " x ", span.z(),
        "; a mesh that is not flat but tiny needs rescaling: coordinates are read as floats)"));
  }
  return out;
}

void CountEdges(const TriangleMesh& mesh, MeshLoadReport* report) {
  std::vector<std::pair<int32_t, int32_t>> edges;
  edges.reserve(mesh.faces.size() * 3);
  for (const auto& f : mesh.faces) {
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
    for (int k = 0; k < 3; ++k) {
      const int32_t a = f[k], b = f[(k + 1) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i + 1;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1) ++report->boundary_edges;
    if (j - i > 2) ++report->non_manifold_edges;
    i = j;
  }
}

int PlyTypeSize(absl::string_view t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 1;  // unknown: assimp will complain; count it as small
}

absl::Status CountsExceedData(absl::string_view what, double min_bytes, size_t available) {
  if (min_bytes <= static_cast<double>(available)) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(
      "the ", what, " header declares more elements than the file holds (they need at least ",
      static_cast<int64_t>(std::min(min_bytes, 9e18)), " bytes, but only ", available,
      " bytes follow the header); fix the element counts or upload the whole file"));
}

// One property of a PLY element: a scalar of `value_size` bytes, or a list, whose length is an
// integer of `count_size` bytes followed by that many values of `value_size` bytes.
struct PlyProperty {
  bool is_list = false;
  int count_size = 0;
  bool count_signed = false;
  int value_size = 0;
};

// One element of a PLY header: its name, count and properties.
struct PlyElement {
  std::string name;
  double count = 0;
  std::vector<PlyProperty> properties;
};

// A binary PLY's records against its bytes, list lengths included: assimp allocates a list
// from the length it reads before it looks at how many bytes are left (a face of length
// 0x7fffffff made it allocate 32 GB; tests/fuzz/mesh_upload_fuzzer).
absl::Status CheckBinaryPlyRecords(absl::string_view data, const std::vector<PlyElement>& elements,
                                   bool big_endian) {
  size_t pos = 0;
  for (const PlyElement& element : elements) {
    if (element.properties.empty()) continue;  // nothing to read, whatever the count
    for (double i = 0; i < element.count; ++i) {
      const auto cut = [&](absl::string_view why) {
        return absl::InvalidArgumentError(absl::StrCat(
            "the binary PLY's ", element.name, " ", static_cast<int64_t>(i), " of ",
            static_cast<int64_t>(element.count), " ", why,
            "; the file is cut short or its element counts or list lengths are wrong: upload the "
            "whole file or fix them"));
      };
      for (const PlyProperty& property : element.properties) {
        uint64_t values = 1;
        if (property.is_list) {
          if (data.size() - pos < static_cast<size_t>(property.count_size)) {
            return cut("is cut short");
          }
          uint64_t length = 0;
          for (int b = 0; b < property.count_size; ++b) {
            const int k = big_endian ? b : property.count_size - 1 - b;
            length = (length << 8) | static_cast<unsigned char>(data[pos + k]);
          }
          pos += property.count_size;
          if (property.count_signed && (length >> (8 * property.count_size - 1)) != 0) {
            return cut("has a list with a negative length");
          }
          values = length;
        }
        const uint64_t need = values * static_cast<uint64_t>(property.value_size);
        if (need > data.size() - pos) {
          return cut(absl::StrCat("needs ", need, " more bytes for ",
                                  property.is_list ? "a list of " : "a value of ", values,
                                  " values, but only ", data.size() - pos, " are left"));
        }
        pos += need;
      }
    }
  }
  return absl::OkStatus();
}

// An ASCII PLY's records, one per line, each with exactly the values its element's properties
// need: assimp fills the records of a file cut short with zeros instead of failing.
absl::Status CheckAsciiPlyRecords(absl::string_view data, const std::vector<PlyElement>& elements) {
  size_t pos = 0;
  auto next_line = [&]() -> std::optional<absl::string_view> {
    while (pos < data.size()) {
      size_t eol = data.find('\n', pos);
      if (eol == absl::string_view::npos) eol = data.size();
      const absl::string_view line = absl::StripAsciiWhitespace(data.substr(pos, eol - pos));
      pos = eol + 1;
      if (!line.empty()) return line;
    }
    return std::nullopt;
  };
  for (const PlyElement& element : elements) {
    for (double i = 0; i < element.count; ++i) {
      const std::optional<absl::string_view> line = next_line();
      const auto cut = [&](absl::string_view why) {
        return absl::InvalidArgumentError(
            absl::StrCat("the ASCII PLY's ", element.name, " ", static_cast<int64_t>(i), " of ",
                         static_cast<int64_t>(element.count), " ", why,
                         "; the file is cut short or malformed: upload the whole file"));
      };
      if (!line) return cut("is missing");
      const std::vector<absl::string_view> values =
          absl::StrSplit(*line, absl::ByAnyChar(" \t"), absl::SkipEmpty());
      size_t v = 0;
      for (const PlyProperty& property : element.properties) {
        if (v >= values.size()) return cut("has too few values");
        if (!property.is_list) {
          ++v;
          continue;
        }
        double n = 0;
        if (!absl::SimpleAtod(values[v], &n) || n < 0) return cut("has a bad list length");
        v += 1 + static_cast<size_t>(n);
      }
      if (v != values.size())
        return cut(v > values.size() ? "has too few values" : "has too many values");
      // assimp 5.2 throws on a value its fast_atoreal_move cannot read and leaks the mesh it
      // was filling (LeakSanitizer, tests/fuzz/mesh_upload_fuzzer): every value is a number.
      for (absl::string_view value : values) {
        double x = 0;
        if (!absl::SimpleAtod(value, &x) || absl::StrContains(value, '(')) {
          return cut(
              absl::StrCat("has a value that is not a number (\"", value.substr(0, 20), "\")"));
        }
      }
    }
  }
  return absl::OkStatus();
}

// A PLY's declared element counts against the bytes after its header.
absl::Status CheckPlyHeader(absl::string_view bytes) {
  // end_header must be a line of its own: glued to a property line ("...
  // vertex_indices*end_header") assimp reads it as part of the property's name and goes on reading
  // header lines from the binary data (SEGV inside libassimp; tests/fuzz/mesh_upload_fuzzer).
  size_t end = bytes.substr(0, 1 << 20).find("\nend_header");
  if (end != absl::string_view::npos) ++end;
  if (end == absl::string_view::npos) {
    if (absl::StrContains(bytes.substr(0, 1 << 20), "end_header")) {
      return absl::InvalidArgumentError(
          "the PLY header's end_header does not start a line of its own; the file is malformed");
    }
    // A PLY whose header is cut short makes assimp's PLY parser loop forever.
    return absl::InvalidArgumentError(
        "the PLY header is incomplete (no end_header line); upload the whole file");
  }
  // assimp reads past an end_header that does not end its line as more header, into the
  // binary data, and crashes (SEGV inside libassimp; tests/fuzz/mesh_upload_fuzzer).
  const absl::string_view after = bytes.substr(end + 10, 2);
  if (!absl::StartsWith(after, "\n") && !absl::StartsWith(after, "\r\n")) {
    return absl::InvalidArgumentError(
        "the PLY header's end_header is not followed by a line break; the file is malformed");
  }
  const size_t data_start = std::min(bytes.size(), bytes.find('\n', end) + 1);
  bool binary = false, big_endian = false;
  double min_bytes = 0, record = 0;
  std::vector<PlyElement> elements;
  // Every header line must be one PLY defines: assimp 5.2 gets lost in others and leaks the
  // mesh it was building (LeakSanitizer, tests/fuzz/mesh_upload_fuzzer).
  const auto is_type = [](absl::string_view type) {
    static constexpr absl::string_view kTypes[] = {
        "char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
        "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
    return std::find(std::begin(kTypes), std::end(kTypes), type) != std::end(kTypes);
  };
  int64_t line_number = 0;
  for (absl::string_view line : absl::StrSplit(bytes.substr(0, end), '\n')) {
    ++line_number;
    const std::vector<absl::string_view> t =
        absl::StrSplit(line, absl::ByAnyChar(" \t\r"), absl::SkipEmpty());
    if (t.empty()) continue;
    const bool known =
        (line_number == 1 && t.size() == 1 && absl::EqualsIgnoreCase(t[0], "ply")) ||
        t[0] == "comment" || t[0] == "obj_info" ||
        (t[0] == "format" && t.size() == 3 &&
         (t[1] == "ascii" || t[1] == "binary_little_endian" || t[1] == "binary_big_endian")) ||
        (t[0] == "element" && t.size() == 3) ||
        (t[0] == "property" && t.size() == 3 && is_type(t[1])) ||
        (t[0] == "property" && t.size() == 5 && t[1] == "list" && is_type(t[2]) && is_type(t[3]));
    if (!known) {
      return absl::InvalidArgumentError(absl::StrCat(
          "line ", line_number, " of the PLY header is not a PLY header line (\"",
          absl::CEscape(line.substr(0, 40)),
          "\"); expected ply, format, comment, element NAME COUNT, property TYPE NAME or "
          "property list TYPE TYPE NAME, then end_header"));
    }
    if (t[0] == "format" && t.size() > 1) {
      binary = t[1] != "ascii";
      big_endian = t[1] == "binary_big_endian";
    }
    if (t[0] == "element" && t.size() > 2) {
      if (!elements.empty()) min_bytes += elements.back().count * record;
      // assimp reads the count's leading digits ("200000000images0" is 2e8), so only a plain
      // decimal is taken: anything else would dodge the size check below (a 3.2 GB
      // allocation, tests/fuzz/mesh_upload_fuzzer).
      const absl::string_view digits = t[2];
      if (digits.size() > 18 || !std::all_of(digits.begin(), digits.end(), absl::ascii_isdigit)) {
        return absl::InvalidArgumentError(
            absl::StrCat("line ", line_number, " of the PLY header gives element \"",
                         absl::CEscape(t[1].substr(0, 20)), "\" the count \"",
                         absl::CEscape(digits.substr(0, 20)),
                         "\"; an element count is a non-negative decimal integer"));
      }
      double c = 0;
      (void)absl::SimpleAtod(digits, &c);
      elements.push_back({.name = std::string(t[1]), .count = c});
      record = 0;
    }
    if (t[0] == "property" && t.size() > 2 && !elements.empty()) {
      // binary: the fixed size, or a list's count; ascii: at least one digit and a separator
      const bool is_list = t[1] == "list";
      if (is_list &&
          (t[2] == "float" || t[2] == "float32" || t[2] == "double" || t[2] == "float64")) {
        return absl::InvalidArgumentError(absl::StrCat(
            "line ", line_number, " of the PLY header gives a list a ", t[2],
            " length; a list's length type is an integer type (uchar, ushort, uint, ...)"));
      }
      record += !binary ? 2 : (is_list ? PlyTypeSize(t[2]) : PlyTypeSize(t[1]));
      elements.back().properties.push_back({
          .is_list = is_list,
          .count_size = is_list ? PlyTypeSize(t[2]) : 0,
          .count_signed = is_list && !absl::StartsWith(t[2], "u"),
          .value_size = PlyTypeSize(is_list ? t[3] : t[1]),
      });
    }
  }
  if (!elements.empty()) min_bytes += elements.back().count * record;
  RETURN_IF_ERROR(CountsExceedData("PLY", min_bytes, bytes.size() - data_start));
  const absl::string_view data = bytes.substr(data_start);
  RETURN_IF_ERROR(binary ? CheckBinaryPlyRecords(data, elements, big_endian)
                         : CheckAsciiPlyRecords(data, elements));
  return absl::OkStatus();
}

// An OFF's declared counts against its size ("x y z" >= 6 bytes, "3 a b c" >= 8 bytes).
// assimp 5.2's OFF reader replaces a vertex index past the end by the last vertex (one log
// line, no error), so a broken face would silently become another one, and on face lines it
// cannot read it writes past its arrays (ASan: SEGV inside libassimp, and CGAL crashing on what
// it built; found by tests/fuzz/mesh_upload_fuzzer). So an OFF reaches it only if it is
// well-formed: `vertices` lines of at least 3 numbers, then `faces` lines `n i1 .. in` with
// 3 <= n <= 9 and every index in range, optionally followed by numbers (a colour).
// `body` is the text after the counts line.
absl::Status CheckOffBody(absl::string_view body, int64_t vertices, int64_t faces) {
  const auto bad = [](int64_t line, absl::string_view what) {
    return absl::InvalidArgumentError(
        absl::StrCat("line ", line, " after the OFF counts line ", what,
                     "; fix the file (vertex lines: X Y Z, face lines: N I1 .. IN with 0-based "
                     "indices) or upload the whole file"));
  };
  int64_t record = 0;
  int64_t line_number = 0;
  for (absl::string_view line : absl::StrSplit(body, '\n')) {
    ++line_number;
    line = absl::StripAsciiWhitespace(line.substr(0, line.find('#')));
    if (line.empty()) continue;  // assimp skips blank and comment lines
    if (record >= vertices + faces) break;
    const int64_t face = record++ - vertices;
    const std::vector<absl::string_view> tokens =
        absl::StrSplit(line, absl::ByAnyChar(" \t\r"), absl::SkipEmpty());
    for (absl::string_view token : tokens) {
      double x = 0;
      if (!absl::SimpleAtod(token, &x) || absl::StrContains(token, '(')) {
        return bad(line_number, absl::StrCat("has a value that is not a number (\"",
                                             token.substr(0, 20), "\")"));
      }
    }
    if (face < 0) {
      if (tokens.size() < 3) return bad(line_number, "is a vertex with fewer than 3 coordinates");
      continue;
    }
    int64_t corners = 0;
    if (!absl::SimpleAtoi(tokens[0], &corners) || corners < 3 || corners > 9) {
      return bad(line_number, absl::StrCat("is face ", face, " with \"", tokens[0].substr(0, 20),
                                           "\" corners (3 to 9 are read)"));
    }
    if (static_cast<int64_t>(tokens.size()) < 1 + corners) {
      return bad(line_number, absl::StrCat("is face ", face, " with fewer indices than its ",
                                           corners, " corners"));
    }
    for (int64_t k = 1; k <= corners; ++k) {
      int64_t index = 0;
      if (!absl::SimpleAtoi(tokens[k], &index) || index < 0 || index >= vertices) {
        return absl::InvalidArgumentError(
            absl::StrCat("face ", face, " of the OFF file refers to vertex ",
                         tokens[k].substr(0, 20), " but the file declares ", vertices,
                         " vertices (0-based indices); fix the face's indices or the counts line"));
      }
    }
  }
  if (record < vertices + faces) {
    return absl::InvalidArgumentError(absl::StrCat(
        "the OFF file declares ", vertices, " vertices and ", faces, " faces but has only ", record,
        " vertex and face lines; it is cut short: upload the whole file or fix the counts"));
  }
  return absl::OkStatus();
}

absl::Status CheckOffHeader(absl::string_view bytes) {
  std::vector<double> numbers;
  size_t pos = 0;
  bool keyword = false;
  while (pos < bytes.size() && numbers.size() < 2) {
    size_t eol = bytes.find('\n', pos);
    if (eol == absl::string_view::npos) eol = bytes.size();
    absl::string_view line = bytes.substr(pos, eol - pos);
    line = line.substr(0, line.find('#'));
    for (absl::string_view tok :
         absl::StrSplit(line, absl::ByAnyChar(" \t\r"), absl::SkipEmpty())) {
      double x = 0;
      if (!keyword && !absl::SimpleAtod(tok, &x)) {
        keyword = true;  // OFF, COFF, NOFF, ...
        continue;
      }
      keyword = true;
      int64_t count = 0;
      if (!absl::SimpleAtoi(tok, &count) || count < 0) {
        return absl::InvalidArgumentError(absl::StrCat(
            "the OFF header's vertex and face counts must be non-negative integers, not \"",
            tok.substr(0, 20), "\"; fix the line after OFF (vertices faces edges)"));
      }
      numbers.push_back(static_cast<double>(count));
      if (numbers.size() == 2) break;
    }
    pos = eol + 1;
  }
  if (numbers.size() < 2) {
    return absl::InvalidArgumentError(
        "the OFF file has no vertex and face counts after its OFF keyword; upload the whole "
        "file");
  }
  RETURN_IF_ERROR(CountsExceedData("OFF", numbers[0] * 6 + numbers[1] * 8,
                                   pos < bytes.size() ? bytes.size() - pos : 0));
  return CheckOffBody(bytes.substr(std::min(pos, bytes.size())), static_cast<int64_t>(numbers[0]),
                      static_cast<int64_t>(numbers[1]));
}

// assimp 5.2's ASCII STL reader leaks the aiMesh and aiNode of a solid whenever it gives up on
// it (it throws past the raw pointers it keeps in a local vector; seen with LeakSanitizer, and
// tests/fuzz/mesh_upload_fuzzer found ways round a mere facet count): the text ends inside a
// facet or right after `vertex` / `normal`, a coordinate it cannot parse (fast_atoreal_move
// throws), a facet with fewer than 3 vertices or without `normal`, a solid without a complete
// facet, a solid name of 1024 characters or more. A server leaking on every such upload can be made
// to run out of memory, so this walks the text as assimp does and lets it see only files it reads
// through.
absl::Status CheckAsciiStl(absl::string_view file) {
  const auto incomplete = [](absl::string_view what) {
    return absl::InvalidArgumentError(absl::StrCat(
        "the ASCII STL file is incomplete or malformed (", what,
        "); upload the whole file: `solid NAME`, then per triangle `facet normal X Y Z`, "
        "`outer loop`, three `vertex X Y Z` lines, `endloop`, `endfacet`, and `endsolid` last"));
  };
  // assimp reads the text as a C string: it ends at the first NUL.
  const absl::string_view bytes = file.substr(0, file.find('\0'));
  // assimp's IsSpaceOrNewLine, and its SkipSpaces (which stays on the line).
  const auto is_space = [](char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f';
  };
  const auto is_blank = [](char c) { return c == ' ' || c == '\t'; };
  size_t pos = 0;
  const auto at = [&](size_t p) { return p < bytes.size() ? bytes[p] : '\0'; };
  const auto skip_blanks = [&] {
    while (is_blank(at(pos))) ++pos;
  };
  const auto next_token = [&]() -> absl::string_view {
    while (is_space(at(pos))) ++pos;
    const size_t start = pos;
    while (pos < bytes.size() && !is_space(bytes[pos])) ++pos;
    return bytes.substr(start, pos - start);
  };
  const auto digits = [&] {  // strtoul10_64: throws unless a digit comes first
    if (!absl::ascii_isdigit(at(pos))) return false;
    while (absl::ascii_isdigit(at(pos))) ++pos;
    return true;
  };
  // One number as fast_atoreal_move reads it (it throws where this returns false).
  const auto real = [&] {
    skip_blanks();
    if (at(pos) == '-' || at(pos) == '+') ++pos;
    const absl::string_view word = bytes.substr(pos, 3);
    if (absl::EqualsIgnoreCase(word, "nan") || absl::EqualsIgnoreCase(word, "inf")) {
      pos += 3;
      if (absl::EqualsIgnoreCase(bytes.substr(pos, 5), "inity")) pos += 5;
      return true;
    }
    const bool dot_digit = at(pos) == '.' && absl::ascii_isdigit(at(pos + 1));
    if (!absl::ascii_isdigit(at(pos)) && !dot_digit) return false;
    if (at(pos) != '.') digits();
    if (at(pos) == '.' && absl::ascii_isdigit(at(pos + 1))) {
      ++pos;
      digits();
    } else if (at(pos) == '.') {
      ++pos;
    }
    if (at(pos) == 'e' || at(pos) == 'E') {
      ++pos;
      if (at(pos) == '-' || at(pos) == '+') ++pos;
      if (!digits()) return false;
    }
    return true;
  };
  const auto three_reals = [&] { return real() && real() && real(); };
  bool any_solid = false;
  for (absl::string_view token = next_token(); !token.empty(); token = next_token()) {
    if (!absl::StartsWith(token, "solid")) {
      if (!any_solid) return incomplete("it does not start with `solid`");
      break;  // assimp ignores what follows the last solid
    }
    any_solid = true;
    // The name: what follows "solid" up to the next blank, on the same line.
    pos = pos - token.size() + 5;
    skip_blanks();
    const size_t name_start = pos;
    while (pos < bytes.size() && !is_space(bytes[pos])) ++pos;
    if (pos - name_start >= 1024) return incomplete("a solid name of 1024 characters or more");
    int facets = 0;
    int vertices = 3;  // of the facet being read; 3 before the first one
    bool ended = false;
    for (absl::string_view t = next_token(); !t.empty(); t = next_token()) {
      if (t == "facet" && pos < bytes.size()) {
        if (vertices < 3) return incomplete("a facet with fewer than 3 vertices");
        ++facets;
        vertices = 0;
        ++pos;  // assimp skips the character after "facet", then blanks
        skip_blanks();
        // Without "normal" assimp stores one normal for the facet instead of three, and gives
        // up at the end (normals and positions do not match).
        if (bytes.substr(pos, 6) != "normal") return incomplete("a facet without `normal`");
        if (pos + 6 >= bytes.size()) return incomplete("it ends inside a facet");
        pos += 7;
        if (!three_reals()) return incomplete("a facet normal that is not three numbers");
      } else if (t == "vertex") {
        if (vertices >= 3) continue;  // assimp drops a 4th vertex (and any before a facet)
        if (pos >= bytes.size()) return incomplete("it ends inside a facet");
        ++pos;  // the character after "vertex"
        if (!three_reals()) return incomplete("a vertex that is not three numbers");
        ++vertices;
      } else if (absl::StartsWith(t, "endsolid")) {
        pos = std::min(bytes.size(), bytes.find('\n', pos));  // assimp skips the rest of the line
        ended = true;
        break;
      }
    }
    if (!ended) return incomplete("there is no final `endsolid` line");
    if (vertices < 3) return incomplete("a facet with fewer than 3 vertices");
    if (facets == 0) return incomplete("a solid without facets");
  }
  return absl::OkStatus();
}

// assimp 5.2's base64 decoder (glTF data URIs) allocates the output, then throws on a
// character outside the alphabet and leaks it (LeakSanitizer, tests/fuzz/mesh_upload_fuzzer):
// every `;base64,` payload must be whole base64 (length a multiple of 4, '=' only at the end).
absl::Status CheckBase64DataUris(absl::string_view bytes) {
  for (size_t p = bytes.find(";base64,"); p != absl::string_view::npos;
       p = bytes.find(";base64,", p + 8)) {
    const size_t start = p + 8;
    const size_t end = std::min(bytes.size(), bytes.find('"', start));
    const absl::string_view data = bytes.substr(start, end - start);
    size_t padding = 0;
    bool ok = data.size() % 4 == 0;
    for (size_t i = 0; ok && i < data.size(); ++i) {
      const char c = data[i];
      if (c == '=') {
        ok = ++padding <= 2;
      } else {
        ok = padding == 0 && (absl::ascii_isalnum(c) || c == '+' || c == '/');
      }
    }
    if (!ok) {
      return absl::InvalidArgumentError(absl::StrCat(
          "the glTF data URI at byte ", start,
          " is not valid base64 (only A-Z a-z 0-9 + /, '=' padding at the end, a length that is "
          "a multiple of 4); re-export the file"));
    }
  }
  return absl::OkStatus();
}

// Inputs known to hang assimp 5.2, leak inside it, or make it allocate far more than the file
// could hold (which the kernel's overcommit turns into an OOM kill instead of std::bad_alloc).
// `format` is the one assimp will be told (never kAuto): only that format's importers run.
absl::Status CheckKnownAssimpTraps(absl::string_view bytes, MeshFormat format, int64_t max_faces) {
  const absl::string_view head = absl::StripLeadingAsciiWhitespace(bytes.substr(0, 64));
  switch (format) {
    case MeshFormat::kStl:  // assimp reads it as ASCII if it is not binary and starts so
      if (absl::StartsWith(head, "solid") && !IsBinaryStl(bytes)) return CheckAsciiStl(bytes);
      return absl::OkStatus();
    case MeshFormat::kGlb:  // assimp gives up on a file without the magic by itself
      if (!absl::StartsWith(bytes, "glTF")) return absl::OkStatus();
      [[fallthrough]];
    case MeshFormat::kGltf:
      RETURN_IF_ERROR(CheckGltfStructure(bytes, max_faces));
      return CheckBase64DataUris(bytes);
    case MeshFormat::kPly:  // assimp gives up on a file without the magic by itself, and
                            // takes it in any case ("plY" went unchecked, and leaked)
      if (absl::StartsWithIgnoreCase(head, "ply")) return CheckPlyHeader(bytes);
      return absl::OkStatus();
    case MeshFormat::kOff:
      return CheckOffHeader(bytes);
    case MeshFormat::kObj:
    case MeshFormat::kAuto:
      return absl::OkStatus();
  }
  return absl::OkStatus();
}

absl::StatusOr<LoadedMesh> Load(absl::string_view bytes, const LoadMeshOptions& options) {
  if (bytes.empty()) {
    return absl::InvalidArgumentError(
        "the mesh file is empty (0 bytes); upload the file's contents");
  }
  MeshFormat format = options.format == MeshFormat::kAuto ? DetectFormat(bytes) : options.format;
  // glTF comes as text or as binary (GLB); a client naming either gets the one its bytes are,
  // since assimp's glTF importers read only the flavour of the name they are given.
  if (format == MeshFormat::kGltf && absl::StartsWith(bytes, "glTF")) format = MeshFormat::kGlb;
  if (format == MeshFormat::kGlb &&
      absl::StartsWith(absl::StripLeadingAsciiWhitespace(bytes), "{")) {
    format = MeshFormat::kGltf;
  }
  if (format == MeshFormat::kAuto) return UnknownFormatError(bytes);
  RETURN_IF_ERROR(CheckKnownAssimpTraps(bytes, format, options.max_faces));
  Assimp::Importer importer;
  const aiScene* scene = nullptr;
  std::string obj_bytes;
  std::vector<Vec3> obj_records;
  if (format == MeshFormat::kObj) {
    ASSIGN_OR_RETURN(obj_bytes, PrepareObj(bytes, &obj_records));
    // Only `f` statements start with 'f' there; without any, assimp would only say "too small".
    if (!absl::StartsWith(obj_bytes, "f") && !absl::StrContains(obj_bytes, "\nf")) {
      return NoTrianglesError();
    }
    scene = Read(importer, obj_bytes, "obj");
  } else {
    scene = Read(importer, bytes, AssimpHint(format));
  }
  if (scene == nullptr) {
    return ImportError(importer, format, options.format == MeshFormat::kAuto);
  }
  const bool is_obj = format == MeshFormat::kObj;
  ASSIGN_OR_RETURN(LoadedMesh loaded, BuildMesh(*scene, IsTextEncoded(format, bytes),
                                                is_obj ? &obj_records : nullptr, options));
  importer.FreeScene();

  OrientationRepair repair;
  RETURN_IF_ERROR(OrientConsistently(loaded.mesh, &repair));
  loaded.report.reoriented_faces = repair.reoriented_faces;
  loaded.report.flipped_inside_out = repair.flipped_inside_out;
  CountEdges(loaded.mesh, &loaded.report);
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
