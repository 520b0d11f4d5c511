// libFuzzer target over the upload path of graspd: the bytes a client streams to UploadMesh
// (or sends inline in a Plan) go through MeshStore::Put exactly as the server does it (SHA-256,
// LoadMeshFromBytes: our readers, assimp for glTF/GLB, joining, validation, CGAL orientation), and
// a small mesh that is accepted is coarsened into a short hierarchy, as the first Plan on it would.
//
// Input: the first byte picks the format hint (byte % 7: auto, obj, ply, stl, off, gltf, glb,
// the values a client can send); the rest is the file. Invariants checked beyond "no crash, no
// sanitizer report": a rejected mesh is InvalidArgument or ResourceExhausted with a message,
// an accepted one has only in-range, finite data, and the hierarchy either builds with valid
// levels or fails with a status (never a crash).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/mesh/mesh_format.h"
#include "server/mesh_store.h"

namespace {

using graspd::MeshFormat;

// Bigger accepted meshes are still loaded and validated, but not coarsened: GH simplification
// of thousands of faces would cut the executions per second by orders of magnitude.
constexpr int kMaxHierarchyFaces = 2000;
// A tiny face limit, so that the ResourceExhausted path is exercised too; it is far above what
// fits in -max_len anyway for most formats.
constexpr int64_t kMaxFaces = 200'000;

[[noreturn]] void Fail(const char* what, const absl::Status& status) {
  std::fprintf(stderr, "mesh_upload_fuzzer invariant broken: %s (%s)\n", what,
               status.ToString().c_str());
  std::abort();
}

MeshFormat FormatOf(uint8_t byte) {
  static constexpr MeshFormat kFormats[] = {MeshFormat::kAuto, MeshFormat::kObj, MeshFormat::kPly,
                                            MeshFormat::kStl,  MeshFormat::kOff, MeshFormat::kGltf,
                                            MeshFormat::kGlb};
  return kFormats[byte % 7];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const MeshFormat format = FormatOf(data[0]);
  const absl::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);

  // A fresh store per input: nothing carries over between executions.
  graspd::server::MeshStore store({.capacity_bytes = size_t{64} << 20, .max_faces = kMaxFaces});
  absl::StatusOr<graspd::server::MeshPutResult> put = store.Put(bytes, format);
  if (!put.ok()) {
    const absl::StatusCode code = put.status().code();
    if (code != absl::StatusCode::kInvalidArgument &&
        code != absl::StatusCode::kResourceExhausted) {
      Fail("upload rejected with an unexpected code", put.status());
    }
    if (put.status().message().empty()) Fail("upload rejected without a message", put.status());
    return 0;
  }

  const graspd::TriangleMesh& mesh = put->record->loaded.mesh;
  const int64_t num_vertices = static_cast<int64_t>(mesh.vertices.size());
  if (mesh.num_faces() == 0) Fail("accepted a mesh without faces", absl::OkStatus());
  for (const auto& v : mesh.vertices) {
    if (!v.allFinite()) Fail("accepted a non-finite vertex", absl::OkStatus());
  }
  for (const auto& face : mesh.faces) {
    for (const auto index : face) {
      if (index < 0 || index >= num_vertices) {
        Fail("accepted a face with an out-of-range vertex", absl::OkStatus());
      }
    }
  }
  const graspd::server::MeshStats& stats = put->record->stats;
  if (!std::isfinite(stats.bounding_radius) || !(stats.bounding_radius > 0.0)) {
    Fail("accepted a mesh with a bad bounding radius", absl::OkStatus());
  }

  if (mesh.num_faces() > kMaxHierarchyFaces) return 0;
  // Two coarsening steps towards 8 faces: enough to run the simplifier, the re-normalisation of
  // every level and the face matchers on whatever the loader let through.
  absl::StatusOr<graspd::MeshHierarchy> hierarchy =
      graspd::MeshHierarchy::Build(mesh, {.coarsening_steps = 2, .top_faces = 8});
  if (!hierarchy.ok()) {
    if (hierarchy.status().message().empty()) {
      Fail("hierarchy failed without a message", hierarchy.status());
    }
    return 0;
  }
  for (int l = 0; l < hierarchy->num_levels(); ++l) {
    if (hierarchy->level(l).mesh_N.num_faces() <= 0) {
      Fail("a hierarchy level has no faces", absl::OkStatus());
    }
  }
  for (int l = hierarchy->num_levels() - 2; l >= 0; --l) {
    const int coarse_faces = hierarchy->level(l + 1).mesh_N.num_faces();
    for (int f = 0; f < coarse_faces; ++f) {
      const int fine = hierarchy->MatchDown(l, f);
      if (fine < 0 || fine >= hierarchy->level(l).mesh_N.num_faces()) {
        Fail("MatchDown returned a face that does not exist", absl::OkStatus());
      }
    }
  }
  return 0;
}
