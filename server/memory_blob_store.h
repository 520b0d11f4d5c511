// The in-process BlobStore: a byte-bounded LRU map, for a single server and for tests.
//
//   MemoryBlobStore store(/*capacity_bytes=*/64 << 20);
//   store.Put("a", "payload");
//   std::optional<std::string> a = store.Get("a");  // "payload" unless evicted
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "server/blob_store.h"
#include "server/byte_lru.h"

namespace graspd::server {

struct MemoryBlobStoreStats {
  size_t capacity_bytes = 0;
  size_t bytes = 0;  // keys + values currently held
  size_t entries = 0;
  int64_t evictions = 0;  // entries dropped to make room
  int64_t rejected = 0;   // Puts not stored because key + value exceed the capacity
};

// Thread-safe. An entry costs key.size() + value.size() bytes; Put evicts least recently used
// entries (Get counts as a use) until the total fits `capacity_bytes`. An entry larger than
// the capacity is not stored, and replaces (drops) any older value under its key.
class MemoryBlobStore final : public BlobStore {
 public:
  explicit MemoryBlobStore(size_t capacity_bytes) : lru_(capacity_bytes) {}

  std::optional<std::string> Get(absl::string_view key) override;
  void Put(absl::string_view key, std::string value) override;
  void Discard(absl::string_view key, absl::string_view reason) override;

  MemoryBlobStoreStats stats() const;

 private:
  mutable absl::Mutex mu_;
  ByteLru<std::string, std::string> lru_ ABSL_GUARDED_BY(mu_);
  int64_t rejected_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace graspd::server
