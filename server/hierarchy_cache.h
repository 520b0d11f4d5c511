// The service's cache of built mesh hierarchies, keyed by (mesh SHA-256, u, o), bounded by
// bytes, building each missing hierarchy once however many requests want it (single flight).
// With a shared store (graspd --redis) behind it, a missing hierarchy is first looked up there
// (MeshHierarchy::Deserialize: versioned and checksummed; an entry that fails it, or is for
// other (u, o), is discarded and rebuilt) and a built one is stored there (Serialize), so
// replicas build each hierarchy once between them.
//
//   HierarchyCache cache(/*capacity_bytes=*/512 << 20);
//   bool from_cache = false;
//   ASSIGN_OR_RETURN(std::shared_ptr<const MeshHierarchy> h,
//                    cache.GetOrBuild({mesh_id, 4, 100}, [&] { return BuildShared(mesh, opt); },
//                                     &from_cache));
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "absl/status/statusor.h"
#include "core/common/stop_token.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "server/blob_store.h"
#include "server/single_flight_cache.h"

namespace graspd::server {

// What a hierarchy depends on: the mesh's bytes (by hash) and the two build options.
struct HierarchyKey {
  std::string mesh_id;       // Sha256Hex of the uploaded bytes
  int coarsening_steps = 4;  // u (HierarchyOptions::coarsening_steps)
  int64_t top_faces = 100;   // o (HierarchyOptions::top_faces)

  HierarchyOptions options() const {
    return {.coarsening_steps = coarsening_steps, .top_faces = top_faces};
  }

  friend bool operator==(const HierarchyKey&, const HierarchyKey&) = default;
  template <typename H>
  friend H AbslHashValue(H h, const HierarchyKey& key) {
    return H::combine(std::move(h), key.mesh_id, key.coarsening_steps, key.top_faces);
  }
};

using HierarchyCacheStats = SingleFlightCacheStats;

// Thread-safe. An entry is charged MeshHierarchy::ByteSize() plus its key. A hierarchy larger
// than the whole capacity is built and returned but not kept. Callers keep the hierarchies
// they hold alive (shared_ptr) however the cache evicts.
class HierarchyCache {
 public:
  using Ptr = std::shared_ptr<const MeshHierarchy>;
  using Builder = std::function<absl::StatusOr<Ptr>()>;

  // `shared` (optional, not owned, must outlive the cache): the store shared with other
  // replicas, consulted on a local miss (inside the single flight) and filled after a build.
  explicit HierarchyCache(size_t capacity_bytes, BlobStore* shared = nullptr);

  // The cached hierarchy for `key`, or `build`'s result, run once for all concurrent callers
  // of the same key (they wait for it and share its value or its error; errors are not
  // cached). `*from_cache` (optional) is true only if the hierarchy was already built when
  // this call came: a caller that waited for someone else's build gets false (it paid the
  // wait; stats count it as a join). `stop` (optional) lets a waiting caller give up with
  // Cancelled / DeadlineExceeded. See SingleFlightCache::GetOrBuild for the builder's rules.
  absl::StatusOr<Ptr> GetOrBuild(const HierarchyKey& key, const Builder& build,
                                 bool* from_cache = nullptr, const StopToken* stop = nullptr);
  // The same, with where the value came from in `*source` (kJoined: this caller waited for
  // another caller's build; kShared: this caller loaded it from the shared store instead of
  // running `build`), for callers that count a join as a hit.
  absl::StatusOr<Ptr> GetOrBuildWithSource(const HierarchyKey& key, const Builder& build,
                                           CacheSource* source, const StopToken* stop = nullptr);

  // The hierarchy if it is cached, else nullptr; no build, no stats, no recency change.
  Ptr Peek(const HierarchyKey& key) const { return cache_.Peek(key); }

  HierarchyCacheStats stats() const { return cache_.stats(); }

  // The builder most callers want: MeshHierarchy::Build on `mesh_O`, shared.
  static absl::StatusOr<Ptr> Build(const TriangleMesh& mesh_O, const HierarchyOptions& options);

  // The shared store's key of a hierarchy: "hier:<mesh id>:<u>:<o>".
  static std::string SharedKey(const HierarchyKey& key);

 private:
  // `build` behind the shared store; `*shared_hit` tells whether the store answered.
  absl::StatusOr<Ptr> BuildOrLoad(const HierarchyKey& key, const Builder& build,
                                  bool* shared_hit) const;

  BlobStore* const shared_;
  SingleFlightCache<HierarchyKey, MeshHierarchy> cache_;
};

}  // namespace graspd::server
