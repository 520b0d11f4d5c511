// The shared key-value store behind the service's caches: an in-process version
// (MemoryBlobStore, for tests) and a Redis-backed one shared by replicas (RedisBlobStore,
// server/redis_blob_store.h, graspd --redis). MeshStore and HierarchyCache put it behind their
// local LRU when given one.
//
//   std::unique_ptr<BlobStore> store = std::make_unique<MemoryBlobStore>(64 << 20);
//   store->Put("hierarchy/" + key, hierarchy.Serialize());
//   if (std::optional<std::string> blob = store->Get("hierarchy/" + key)) { ... }
#pragma once

#include <optional>
#include <string>

#include "absl/strings/string_view.h"

namespace graspd::server {

// Implementations are thread-safe. A store is a cache, not a database: Put may drop the value
// (size bounds, eviction, an unreachable backend), so callers must be able to rebuild anything
// they put. Hence no Status: a miss and an unavailable backend both read as "absent".
class BlobStore {
 public:
  virtual ~BlobStore() = default;

  // The value last put under `key`, or nullopt if there is none (never put, evicted, dropped).
  virtual std::optional<std::string> Get(absl::string_view key) = 0;
  // Stores `value` under `key`, replacing any previous value. Best effort (see above).
  virtual void Put(absl::string_view key, std::string value) = 0;
  // The value Get returned for `key` was unusable (corrupt, wrong version, wrong content):
  // drops it so nobody is served it again. `reason` is for the store's log.
  virtual void Discard(absl::string_view key, absl::string_view reason) = 0;
};

}  // namespace graspd::server
