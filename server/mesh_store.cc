#include "server/mesh_store.h"

#include <optional>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/content_hash.h"
#include "core/common/status_macros.h"
#include "core/mesh/normalizing_frame.h"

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

namespace {

constexpr absl::string_view kSharedHeader = "graspd-mesh 1 ";

// glTF and GLB hints both read either (the loader follows the bytes).
bool SameReader(MeshFormat a, MeshFormat b) {
  const auto gltf = [](MeshFormat f) { return f == MeshFormat::kGltf || f == MeshFormat::kGlb; };
  return a == b || (gltf(a) && gltf(b));
}

}  // namespace

std::string MeshStore::SharedKey(absl::string_view id) { return absl::StrCat("mesh:", id); }

std::string MeshStore::SharedValue(absl::string_view bytes, MeshFormat format) {
  return absl::StrCat(kSharedHeader, MeshFormatName(format), "\n", bytes);
}

absl::StatusOr<std::shared_ptr<const MeshRecord>> MeshStore::Load(const std::string& id,
                                                                  absl::string_view bytes,
                                                                  MeshFormat format) const {
  ASSIGN_OR_RETURN(
      LoadedMesh loaded,
      LoadMeshFromBytes(bytes, {.format = format,
                                .max_faces = options_.max_faces,
                                .max_decompressed_bytes = options_.max_decompressed_bytes}));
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
}

absl::StatusOr<MeshPutResult> MeshStore::Put(absl::string_view bytes, MeshFormat format,
                                             const StopToken* stop) {
  return PutHashed(Sha256Hex(bytes), bytes, format, stop);
}

absl::StatusOr<MeshPutResult> MeshStore::PutHashed(std::string id, absl::string_view bytes,
                                                   MeshFormat format, const StopToken* stop) {
  auto load = [&]() -> absl::StatusOr<std::shared_ptr<const MeshRecord>> {
    ASSIGN_OR_RETURN(std::shared_ptr<const MeshRecord> record, Load(id, bytes, format));
    // Valid bytes only, so other replicas can load them.
    if (options_.shared != nullptr) options_.shared->Put(SharedKey(id), SharedValue(bytes, format));
    return record;
  };
  CacheSource source = CacheSource::kBuilt;
  ASSIGN_OR_RETURN(std::shared_ptr<const MeshRecord> record,
                   cache_.GetOrBuild(id, load, &source, stop));
  // A format hint means the same whether or not the bytes are held: bytes held as read in
  // another format are read again in this one (the id, the SHA-256 of the bytes, cannot tell
  // formats apart), so a hint that a server without them would refuse is refused here with
  // the same error. Only a hint that disagrees pays for it.
  if (source != CacheSource::kBuilt && format != MeshFormat::kAuto &&
      !SameReader(format, record->loaded.format)) {
    RETURN_IF_ERROR(Load(id, bytes, format).status());
  }
  // Held here but uploaded again: a client uploads after a NOT_FOUND, so some replica lacks
  // it (the shared copy expired or the shared store was flushed): store it again.
  if (source == CacheSource::kCache && options_.shared != nullptr) {
    options_.shared->Put(SharedKey(id), SharedValue(bytes, record->format));
  }
  // A waiter for a concurrent load did not load either: the answer the client gets ("nothing
  // was parsed again") is the same as for a stored mesh.
  return MeshPutResult{.record = std::move(record),
                       .already_present = source != CacheSource::kBuilt,
                       .source = source};
}

std::shared_ptr<const MeshRecord> MeshStore::GetOrFetch(absl::string_view id, const StopToken* stop,
                                                        CacheSource* source) {
  if (source != nullptr) *source = CacheSource::kCache;
  if (options_.shared == nullptr) return Get(id);
  const std::string key(id);
  bool fetched = false;
  auto fetch = [&]() -> absl::StatusOr<std::shared_ptr<const MeshRecord>> {
    const std::string shared_key = SharedKey(key);
    std::optional<std::string> value = options_.shared->Get(shared_key);
    if (!value.has_value()) return absl::NotFoundError("not in the shared store");
    absl::string_view view = *value;
    const size_t newline = view.find('\n');
    absl::StatusOr<MeshFormat> format = absl::InvalidArgumentError("no header");
    if (view.substr(0, kSharedHeader.size()) == kSharedHeader && newline != view.npos) {
      format = ParseMeshFormat(view.substr(kSharedHeader.size(), newline - kSharedHeader.size()));
    }
    if (!format.ok()) {
      options_.shared->Discard(shared_key, "no valid graspd-mesh 1 header");
      return absl::NotFoundError("corrupt shared entry");
    }
    const absl::string_view bytes = view.substr(newline + 1);
    if (Sha256Hex(bytes) != key) {
      options_.shared->Discard(shared_key,
                               absl::StrCat("the SHA-256 of its ", bytes.size(),
                                            " bytes is not the mesh id (corrupt or truncated)"));
      return absl::NotFoundError("corrupt shared entry");
    }
    absl::StatusOr<std::shared_ptr<const MeshRecord>> record = Load(key, bytes, *format);
    if (!record.ok()) {
      // Another replica accepted it; this one (other limits) cannot: leave it there.
      return absl::NotFoundError(
          absl::StrCat("the shared copy does not load here: ", record.status().message()));
    }
    fetched = true;
    return record;
  };
  CacheSource how = CacheSource::kBuilt;
  absl::StatusOr<std::shared_ptr<const MeshRecord>> record =
      cache_.GetOrBuild(key, fetch, &how, stop);
  if (source != nullptr) {
    *source = how == CacheSource::kBuilt && fetched ? CacheSource::kShared : how;
  }
  return record.ok() ? *record : nullptr;
}

std::shared_ptr<const MeshRecord> MeshStore::Get(absl::string_view id) {
  return cache_.Find(std::string(id));
}

}  // namespace graspd::server
