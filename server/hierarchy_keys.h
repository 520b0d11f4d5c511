// Which hierarchies (coarsening steps u, top faces o) were asked for on each mesh, so GetMesh
// can list the ones still cached. Bounded per mesh: a client sweeping parameters cannot grow
// it without limit. Thread-safe.
//
//   HierarchyKeys keys;
//   keys.Note(mesh_id, 4, 100);
//   for (const auto& [steps, top_faces] : keys.Of(mesh_id)) { ... }
#pragma once

#include <cstddef>
#include <cstdint>
#include <set>
#include <string>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/synchronization/mutex.h"

namespace graspd::server {

class HierarchyKeys {
 public:
  using Keys = std::set<std::pair<int, int64_t>>;  // (coarsening_steps, top_faces)

  // Remembers that a hierarchy (u, o) was asked for on `mesh_id` (up to 64 per mesh).
  void Note(const std::string& mesh_id, int coarsening_steps, int64_t top_faces) {
    constexpr size_t kMaxKeysPerMesh = 64;
    absl::MutexLock lock(&mu_);
    Keys& keys = keys_[mesh_id];
    if (keys.size() < kMaxKeysPerMesh) keys.emplace(coarsening_steps, top_faces);
  }

  // Every key noted on `mesh_id`, in ascending order.
  Keys Of(const std::string& mesh_id) const {
    absl::MutexLock lock(&mu_);
    auto it = keys_.find(mesh_id);
    return it == keys_.end() ? Keys{} : it->second;
  }

 private:
  mutable absl::Mutex mu_;
  absl::flat_hash_map<std::string, Keys> keys_ ABSL_GUARDED_BY(mu_);
};

}  // namespace graspd::server
