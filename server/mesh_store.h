// Uploaded meshes by content hash: validated once, kept decoded, bounded by bytes (LRU).
//
//   MeshStore store({.capacity_bytes = 256 << 20});
//   ASSIGN_OR_RETURN(MeshPutResult put, store.Put(upload_bytes, MeshFormat::kObj));
//   // put.record->id is the mesh id (SHA-256 of the bytes) clients plan with later:
//   std::shared_ptr<const MeshRecord> mesh = store.Get(put.record->id);  // null if evicted
//
// What is kept: the *decoded* mesh (LoadedMesh: TriangleMesh + load report) and its stats,
// not the raw upload bytes. Put has to load the bytes anyway to validate them, so keeping the
// result is free, and every hierarchy build (one per new (u, o) and after each cache eviction)
// needs the TriangleMesh: re-parsing would repeat assimp's import on the request path. The
// decoded form is also the smaller one for text formats (the bunny's OBJ is ~3 MB, its
// vertices + faces ~1.7 MB). The raw bytes are only needed to hand a mesh to another replica:
// with options.shared (graspd --redis), every Put also stores them there under
// SharedKey(id), and GetOrFetch loads a mesh this store lacks from there (checked against its
// id: the SHA-256 of the bytes), so a mesh uploaded to one replica can be planned on another.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/mesh/mesh_format.h"
#include "core/mesh/mesh_loader.h"
#include "core/mesh/normalizing_frame.h"
#include "server/blob_store.h"
#include "server/single_flight_cache.h"

namespace graspd::server {

// What clients are told about a mesh.
struct MeshStats {
  int64_t vertices = 0;  // after joining identical positions (unused ones included)
  int64_t faces = 0;     // triangles, file order after fan triangulation
  // Distance from the centre of the distinct used vertices to the farthest of them, in the
  // caller's units (the scale of the normalised frame).
  double bounding_radius = 0.0;
  // That centre, in the caller's frame: with bounding_radius, the mesh's normalising frame.
  Vec3 center = Vec3::Zero();
  NormalizingFrame frame() const { return {center, bounding_radius}; }
  bool closed = false;  // no boundary and no non-manifold edges
};

// One stored mesh. Immutable once stored; shared by the requests using it.
struct MeshRecord {
  std::string id;                         // Sha256Hex of the uploaded bytes
  MeshFormat format = MeshFormat::kAuto;  // the hint it was first stored with
                                          // (loaded.format: the format it was read as)
  size_t upload_bytes = 0;                // size of the uploaded bytes
  LoadedMesh loaded;                      // loaded.mesh is in the caller's frame
  MeshStats stats;

  // Approximate heap footprint, charged against the store's capacity.
  size_t ByteSize() const;
};

struct MeshPutResult {
  std::shared_ptr<const MeshRecord> record;
  // This call loaded nothing: the bytes were stored before, or a concurrent Put of the same
  // bytes was loading them and this one waited for it. Of any number of concurrent identical
  // Puts into a store without them, exactly one reports false (the one that loaded).
  bool already_present = false;
  CacheSource source = CacheSource::kBuilt;  // which of those it was (kBuilt: loaded here)
};

struct MeshStoreOptions {
  size_t capacity_bytes = size_t{256} << 20;        // decoded meshes kept (MeshRecord::ByteSize)
  int64_t max_faces = LoadMeshOptions{}.max_faces;  // larger uploads are rejected by the loader
  // A gzip upload decompressing to more bytes is rejected (graspd: --max_upload_bytes).
  int64_t max_decompressed_bytes = LoadMeshOptions{}.max_decompressed_bytes;
  // Optional store shared with other replicas (not owned; must outlive the MeshStore).
  BlobStore* shared = nullptr;
};

using MeshStoreStats = SingleFlightCacheStats;

// Thread-safe. Concurrent Puts of the same bytes load them once (the others wait for it and
// report already_present).
class MeshStore {
 public:
  explicit MeshStore(const MeshStoreOptions& options = {});

  // Stores the mesh in `bytes` (format a hint, kAuto to sniff) under Sha256Hex(bytes).
  // Bytes already stored return the existing record without loading them again when `format`
  // is kAuto or the format they were read as; another hint reads them again in that format, so
  // that it fails exactly as it would on a store without them (the id depends on the bytes
  // only; glTF and GLB count as one). Errors (nothing is stored):
  // - the loader's: InvalidArgument for bytes that are not a usable mesh (the message says
  //   why), ResourceExhausted for more than options.max_faces triangles;
  // - InvalidArgument if the decoded mesh alone is larger than the whole store.
  // `stop` (optional) lets a caller waiting for a concurrent identical upload give up.
  absl::StatusOr<MeshPutResult> Put(absl::string_view bytes, MeshFormat format,
                                    const StopToken* stop = nullptr);
  // Put for a caller that has hashed the bytes already (UploadMesh hashes each chunk as it
  // arrives): `id` must be Sha256Hex(bytes).
  absl::StatusOr<MeshPutResult> PutHashed(std::string id, absl::string_view bytes,
                                          MeshFormat format, const StopToken* stop = nullptr);

  // The mesh stored under `id` (marked recently used), or nullptr if it was never uploaded
  // or has been evicted: the caller should ask the client to upload it again.
  std::shared_ptr<const MeshRecord> Get(absl::string_view id);

  // Get, else (with options.shared) the mesh loaded from the shared store, once for
  // concurrent callers, and kept here: `*source` (optional) is kCache for a local hit, kShared
  // when this call loaded it from the shared store, kJoined when it waited for another load.
  // nullptr if neither has it, or the shared copy is unusable: a bad header or bytes whose
  // SHA-256 is not `id` (discarded from the shared store), or bytes this store's limits
  // refuse (left there). Blocks on the shared store (bounded by its timeouts) and on the
  // load: call it from a worker, not a gRPC thread.
  std::shared_ptr<const MeshRecord> GetOrFetch(absl::string_view id,
                                               const StopToken* stop = nullptr,
                                               CacheSource* source = nullptr);

  // The shared store's key of a mesh ("mesh:<id>"), and the value kept there: a one-line
  // header with the format hint, then the uploaded bytes.
  static std::string SharedKey(absl::string_view id);
  static std::string SharedValue(absl::string_view bytes, MeshFormat format);

  MeshStoreStats stats() const { return cache_.stats(); }
  const MeshStoreOptions& options() const { return options_; }

 private:
  absl::StatusOr<std::shared_ptr<const MeshRecord>> Load(const std::string& id,
                                                         absl::string_view bytes,
                                                         MeshFormat format) const;

  const MeshStoreOptions options_;
  SingleFlightCache<std::string, MeshRecord> cache_;
};

}  // namespace graspd::server
