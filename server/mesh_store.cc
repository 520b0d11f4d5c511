#include "server/mesh_store.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/mesh/normalizing_frame.h"
#include "server/content_hash.h"

namespace graspd::server {

size_t MeshRecord::ByteSize() const {
  return sizeof(MeshRecord) + id.capacity() +
         loaded.mesh.vertices.capacity() * sizeof(loaded.mesh.vertices[0]) +
         loaded.mesh.faces.capacity() * sizeof(loaded.mesh.faces[0]);
}

MeshStore::MeshStore(const MeshStoreOptions& options)
    : options_(options),
      cache_(options.capacity_bytes, [](const std::string& id, const MeshRecord& record) {
        return record.ByteSize() + id.capacity();
      }) {}

absl::StatusOr<MeshPutResult> MeshStore::Put(absl::string_view bytes, MeshFormat format,
                                             const StopToken* stop) {
  std::string id = Sha256Hex(bytes);
  auto load = [&]() -> absl::StatusOr<std::shared_ptr<const MeshRecord>> {
    ASSIGN_OR_RETURN(LoadedMesh loaded,
                     LoadMeshFromBytes(bytes, {.format = format, .max_faces = options_.max_faces}));
    auto record = std::make_shared<MeshRecord>();
    record->id = id;
    record->format = format;
    record->upload_bytes = bytes.size();
    record->loaded = std::move(loaded);
    const TriangleMesh& mesh_O = record->loaded.mesh;
    const NormalizingFrame frame = ComputeNormalizingFrame(mesh_O);  // once per mesh
    record->stats = {.vertices = mesh_O.num_vertices(),
                     .faces = mesh_O.num_faces(),
                     .bounding_radius = frame.scale,
                     .center = frame.center,
                     .closed = record->loaded.report.closed()};
    const size_t needed = record->ByteSize() + id.capacity();
    if (needed > options_.capacity_bytes) {
      return absl::InvalidArgumentError(absl::StrCat(
          "the mesh needs ", needed, " bytes decoded (", mesh_O.num_vertices(), " vertices, ",
          mesh_O.num_faces(), " faces) but the server's mesh store holds at most ",
          options_.capacity_bytes, " bytes; upload a smaller (simplified) mesh"));
    }
    return record;
  };
  CacheSource source = CacheSource::kBuilt;
  ASSIGN_OR_RETURN(std::shared_ptr<const MeshRecord> record,
                   cache_.GetOrBuild(id, load, &source, stop));
  // A waiter for a concurrent load did not load either: the answer the client gets ("nothing
  // was parsed again") is the same as for a stored mesh.
  return MeshPutResult{.record = std::move(record),
                       .already_present = source != CacheSource::kBuilt,
                       .source = source};
}

std::shared_ptr<const MeshRecord> MeshStore::Get(absl::string_view id) {
  return cache_.Find(std::string(id));
}

}  // namespace graspd::server
