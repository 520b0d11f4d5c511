// A least-recently-used index bounded by total bytes: the eviction policy shared by the blob
// store, the mesh store and the hierarchy cache. Internal to server/.
//
//   ByteLru<std::string, std::string> lru(/*capacity_bytes=*/1 << 20);
//   lru.Insert("k", "v", /*bytes=*/2);
//   if (std::string* v = lru.Find("k")) { ... }  // also marks "k" most recently used
#pragma once

#include <cstddef>
#include <cstdint>
#include <list>
#include <utility>

#include "absl/container/flat_hash_map.h"

namespace graspd::server {

// Not thread-safe: the owner holds its own lock around every call.
// Each entry is charged the `bytes` its owner names (the owner decides what to count).
template <typename Key, typename Value>
class ByteLru {
 public:
  explicit ByteLru(size_t capacity_bytes) : capacity_bytes_(capacity_bytes) {}

  // The value under `key`, marked most recently used, or nullptr. The pointer is valid until
  // the next Insert or Erase.
  Value* Find(const Key& key) {
    auto it = index_.find(key);
    if (it == index_.end()) return nullptr;
    entries_.splice(entries_.begin(), entries_, it->second);
    return &it->second->value;
  }
  // Like Find but leaves the recency order alone (for introspection).
  const Value* Peek(const Key& key) const {
    auto it = index_.find(key);
    return it == index_.end() ? nullptr : &it->second->value;
  }

  // Stores (key, value) as most recently used, replacing any entry under `key`, then evicts
  // least recently used entries until the total fits the capacity. An entry larger than the
  // whole capacity is not stored (and any old entry under `key` is dropped); returns false.
  bool Insert(const Key& key, Value value, size_t bytes) {
    Erase(key);
    if (bytes > capacity_bytes_) return false;
    while (bytes_ + bytes > capacity_bytes_) EvictOne();
    entries_.push_front(Entry{key, std::move(value), bytes});
    index_.emplace(key, entries_.begin());
    bytes_ += bytes;
    return true;
  }

  // Removes the entry under `key` if there is one (not counted as an eviction).
  bool Erase(const Key& key) {
    auto it = index_.find(key);
    if (it == index_.end()) return false;
    bytes_ -= it->second->bytes;
    entries_.erase(it->second);
    index_.erase(it);
    return true;
  }

  size_t capacity_bytes() const { return capacity_bytes_; }
  size_t bytes() const { return bytes_; }
  size_t size() const { return index_.size(); }
  int64_t evictions() const { return evictions_; }

 private:
  struct Entry {
    Key key;
    Value value;
    size_t bytes;
  };

  void EvictOne() {
    Entry& last = entries_.back();
    bytes_ -= last.bytes;
    index_.erase(last.key);
    entries_.pop_back();
    ++evictions_;
  }

  size_t capacity_bytes_;
  size_t bytes_ = 0;
  int64_t evictions_ = 0;
  std::list<Entry> entries_;  // most recently used first
  absl::flat_hash_map<Key, typename std::list<Entry>::iterator> index_;
};

}  // namespace graspd::server
