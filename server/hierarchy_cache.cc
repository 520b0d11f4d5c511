#include "server/hierarchy_cache.h"

#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"

namespace graspd::server {

HierarchyCache::HierarchyCache(size_t capacity_bytes, BlobStore* shared)
    : shared_(shared), cache_(capacity_bytes, [](const HierarchyKey& key, const MeshHierarchy& h) {
        return h.ByteSize() + sizeof(HierarchyKey) + key.mesh_id.capacity();
      }) {}

std::string HierarchyCache::SharedKey(const HierarchyKey& key) {
  return absl::StrCat("hier:", key.mesh_id, ":", key.coarsening_steps, ":", key.top_faces);
}

absl::StatusOr<HierarchyCache::Ptr> HierarchyCache::BuildOrLoad(const HierarchyKey& key,
                                                                const Builder& build,
                                                                bool* shared_hit) const {
  *shared_hit = false;
  if (shared_ == nullptr) return build();
  const std::string shared_key = SharedKey(key);
  if (std::optional<std::string> blob = shared_->Get(shared_key)) {
    absl::StatusOr<MeshHierarchy> h = MeshHierarchy::Deserialize(*blob);
    if (h.ok() && h->options().coarsening_steps == key.coarsening_steps &&
        h->options().top_faces == key.top_faces && h->num_levels() > 0) {
      *shared_hit = true;
      return std::make_shared<const MeshHierarchy>(*std::move(h));
    }
    // Never served: dropped, rebuilt below and overwritten.
    shared_->Discard(shared_key, h.ok() ? absl::StrCat("it holds a hierarchy of other options (",
                                                       h->options().coarsening_steps, ", ",
                                                       h->options().top_faces, ")")
                                        : std::string(h.status().message()));
  }
  ASSIGN_OR_RETURN(Ptr built, build());
  if (built != nullptr) shared_->Put(shared_key, built->Serialize());
  return built;
}

absl::StatusOr<HierarchyCache::Ptr> HierarchyCache::GetOrBuild(const HierarchyKey& key,
                                                               const Builder& build,
                                                               bool* from_cache,
                                                               const StopToken* stop) {
  CacheSource source = CacheSource::kBuilt;
  absl::StatusOr<Ptr> result = GetOrBuildWithSource(key, build, &source, stop);
  if (from_cache != nullptr) *from_cache = source == CacheSource::kCache;
  return result;
}

absl::StatusOr<HierarchyCache::Ptr> HierarchyCache::GetOrBuildWithSource(const HierarchyKey& key,
                                                                         const Builder& build,
                                                                         CacheSource* source,
                                                                         const StopToken* stop) {
  bool shared_hit = false;
  CacheSource how = CacheSource::kBuilt;
  absl::StatusOr<Ptr> result = cache_.GetOrBuild(
      key, [&] { return BuildOrLoad(key, build, &shared_hit); }, &how, stop);
  if (source != nullptr)
    *source = how == CacheSource::kBuilt && shared_hit ? CacheSource::kShared : how;
  return result;
}

absl::StatusOr<HierarchyCache::Ptr> HierarchyCache::Build(const TriangleMesh& mesh_O,
                                                          const HierarchyOptions& options) {
  ASSIGN_OR_RETURN(MeshHierarchy h, MeshHierarchy::Build(mesh_O, options));
  return std::make_shared<const MeshHierarchy>(std::move(h));
}

}  // namespace graspd::server
