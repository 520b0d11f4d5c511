#include "core/mesh/gltf/gltf_reader.h"

#include <assimp/BaseImporter.h>
#include <assimp/config.h>
#include <assimp/importerdesc.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/common/status_macros.h"
#include "core/mesh/gltf/gltf_checks.h"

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

// assimp 5.2's base64 decoder (glTF data URIs) allocates the output, then throws on a
// character outside the alphabet and leaks it (LeakSanitizer, tests/fuzz/mesh_upload_fuzzer):
// every `;base64,` payload must be whole base64 (length a multiple of 4, '=' only at the end).
// Its media type must also be one glTF buffers and images use: assimp 5.2 leaks a decoded buffer
// whose URI names another (tests/fuzz/mesh_upload_fuzzer: "application/oc---...tet-stream").
absl::Status CheckBase64DataUris(absl::string_view bytes) {
  for (size_t p = bytes.find(";base64,"); p != absl::string_view::npos;
       p = bytes.find(";base64,", p + 8)) {
    const size_t scheme = bytes.rfind("data:", p);
    const absl::string_view media_type = scheme == absl::string_view::npos
                                             ? absl::string_view()
                                             : bytes.substr(scheme + 5, p - scheme - 5);
    if (media_type != "application/octet-stream" && media_type != "application/gltf-buffer" &&
        media_type != "image/png" && media_type != "image/jpeg") {
      return absl::InvalidArgumentError(
          absl::StrCat("the glTF data URI at byte ", p, " has the media type \"",
                       absl::CHexEscape(media_type.substr(0, 60)),
                       "\", not one that glTF buffers or images use (application/octet-stream, "
                       "application/gltf-buffer, image/png, image/jpeg); re-export the file"));
    }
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

// Leaves `importer` only the importers that claim `extension`. Otherwise, when those refuse
// the bytes (two importers claim glTF, and each checks the content first), assimp goes on to
// sniff them with every other importer it has: an upload hinted as glTF that started with "OFF"
// reached the OFF reader, which allocated 32 GB for the face count it declared
// (tests/fuzz/mesh_upload_fuzzer). Only the glTF parsers, which we guard, see an upload.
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

struct Instance {
  const aiMesh* mesh;
  unsigned mesh_index;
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
      out->push_back({scene.mMeshes[m], m, global, identity});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) {
    CollectInstances(scene, node->mChildren[c], global, depth + 1, out);
  }
}

Vec3 Position(const Instance& in, unsigned v) {
  const aiVector3D& p = in.mesh->mVertices[v];
  const double x = p.x, y = p.y, z = p.z;
  if (in.identity) return Vec3(x, y, z);
  const aiMatrix4x4& t = in.transform;
  return Vec3(t.a1 * x + t.a2 * y + t.a3 * z + t.a4, t.b1 * x + t.b2 * y + t.b3 * z + t.b4,
              t.c1 * x + t.c2 * y + t.c3 * z + t.c4);
}

// assimp 5.2 drops, without a word, a triangle with an index past its primitive's vertices:
// a mesh that makes fewer triangles than its primitive's JSON says had such an index. Checked
// only when the scene has one mesh per primitive, in document order, as assimp makes them.
absl::Status CheckNoTriangleDropped(const aiScene& scene,
                                    const std::vector<GltfPrimitiveFaces>& primitives) {
  if (primitives.size() != scene.mNumMeshes) return absl::OkStatus();
  for (unsigned k = 0; k < scene.mNumMeshes; ++k) {
    const GltfPrimitiveFaces& expected = primitives[k];
    const aiMesh* mesh = scene.mMeshes[k];
    if (mesh == nullptr || !expected.triangle_mode) continue;
    if (mesh->mNumFaces >= expected.triangles || expected.indices_accessor.empty()) continue;
    return absl::InvalidArgumentError(
        absl::StrCat("glTF mesh ", expected.mesh.substr(0, 40), " primitive ", expected.primitive,
                     ": the indices accessor ", expected.indices_accessor.substr(0, 40),
                     " refers to a vertex ", "past the ", expected.vertices,
                     " of the POSITION accessor ", expected.position_accessor.substr(0, 40), " (",
                     expected.triangles - mesh->mNumFaces, " of its ", expected.triangles,
                     " triangles); fix the index accessor or the POSITION accessor's count"));
  }
  return absl::OkStatus();
}

absl::StatusOr<PolygonSoup> SoupOfScene(const aiScene& scene) {
  std::vector<Instance> instances;
  if (scene.mRootNode != nullptr) {
    CollectInstances(scene, scene.mRootNode, aiMatrix4x4(), 0, &instances);
  } else {
    for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
      if (scene.mMeshes[m] != nullptr) {
        instances.push_back({scene.mMeshes[m], m, aiMatrix4x4(), true});
      }
    }
  }
  PolygonSoup soup;
  for (const Instance& in : instances) {
    const aiMesh& m = *in.mesh;
    if (m.mNumFaces > 0 && (m.mFaces == nullptr || m.mVertices == nullptr)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "glTF mesh ", in.mesh_index, " has faces but no vertex positions; re-export the file"));
    }
    const size_t base = soup.vertices.size();
    if (base + m.mNumVertices > static_cast<size_t>(std::numeric_limits<int32_t>::max())) {
      return absl::InvalidArgumentError("the glTF file has more than 2^31 - 1 vertices");
    }
    for (unsigned v = 0; v < m.mNumVertices; ++v) soup.vertices.push_back(Position(in, v));
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      if (face.mNumIndices > 0 && face.mIndices == nullptr) {
        return absl::InvalidArgumentError(
            absl::StrCat("glTF mesh ", in.mesh_index, " face ", f, " has no indices"));
      }
      for (unsigned k = 0; k < face.mNumIndices; ++k) {
        if (face.mIndices[k] >= m.mNumVertices) {
          return absl::InvalidArgumentError(
              absl::StrCat("glTF mesh ", in.mesh_index, " face ", f, " refers to vertex ",
                           face.mIndices[k], " but the mesh has only ", m.mNumVertices,
                           " vertices; fix the index accessor or the POSITION accessor's count"));
        }
        soup.corners.push_back(static_cast<int32_t>(base + face.mIndices[k]));
      }
      soup.EndPolygon();
    }
  }
  return soup;
}

}  // namespace

absl::StatusOr<PolygonSoup> ReadGltf(absl::string_view bytes, bool binary, int64_t max_faces) {
  std::vector<GltfPrimitiveFaces> primitives;
  RETURN_IF_ERROR(CheckGltfStructure(bytes, max_faces, &primitives));
  RETURN_IF_ERROR(CheckBase64DataUris(bytes));
  const char* hint = binary ? "glb" : "gltf";
  Assimp::Importer importer;
  KeepOnlyImportersFor(importer, hint);
  importer.SetIOHandler(new NoFileSystem);  // owned by the importer
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
  // No post-processing: soup_to_mesh.h triangulates (fan rule), joins and validates.
  const aiScene* scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), 0u, hint);
  if (scene == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat(
        "could not read the mesh: assimp failed with format \"", hint,
        "\": ", importer.GetErrorString(),
        ". Upload a complete glTF (buffers embedded as data URIs) or GLB file, or give the "
        "file's real format (or none to let the loader detect it)"));
  }
  RETURN_IF_ERROR(CheckNoTriangleDropped(*scene, primitives));
  return SoupOfScene(*scene);
}

}  // namespace graspd
