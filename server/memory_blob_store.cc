#include "server/memory_blob_store.h"

#include <utility>

namespace graspd::server {

std::optional<std::string> MemoryBlobStore::Get(absl::string_view key) {
  absl::MutexLock lock(&mu_);
  std::string* value = lru_.Find(std::string(key));
  if (value == nullptr) return std::nullopt;
  return *value;
}

void MemoryBlobStore::Put(absl::string_view key, std::string value) {
  const size_t bytes = key.size() + value.size();
  absl::MutexLock lock(&mu_);
  if (!lru_.Insert(std::string(key), std::move(value), bytes)) ++rejected_;
}

void MemoryBlobStore::Discard(absl::string_view key, absl::string_view /*reason*/) {
  absl::MutexLock lock(&mu_);
  lru_.Erase(std::string(key));
}

MemoryBlobStoreStats MemoryBlobStore::stats() const {
  absl::MutexLock lock(&mu_);
  return {.capacity_bytes = lru_.capacity_bytes(),
          .bytes = lru_.bytes(),
          .entries = lru_.size(),
          .evictions = lru_.evictions(),
          .rejected = rejected_};
}

}  // namespace graspd::server
