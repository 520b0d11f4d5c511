#include "server/hierarchy_cache.h"

#include "core/common/status_macros.h"

namespace graspd::server {

HierarchyCache::HierarchyCache(size_t capacity_bytes)
    : cache_(capacity_bytes, [](const HierarchyKey& key, const MeshHierarchy& h) {
        return h.ByteSize() + sizeof(HierarchyKey) + key.mesh_id.capacity();
      }) {}

absl::StatusOr<HierarchyCache::Ptr> HierarchyCache::GetOrBuild(const HierarchyKey& key,
                                                               const Builder& build,
                                                               bool* from_cache,
                                                               const StopToken* stop) {
  CacheSource source = CacheSource::kBuilt;
  absl::StatusOr<Ptr> result = cache_.GetOrBuild(key, build, &source, stop);
  if (from_cache != nullptr) *from_cache = source == CacheSource::kCache;
  return result;
}

absl::StatusOr<HierarchyCache::Ptr> HierarchyCache::GetOrBuildWithSource(const HierarchyKey& key,
                                                                         const Builder& build,
                                                                         CacheSource* source,
                                                                         const StopToken* stop) {
  return cache_.GetOrBuild(key, build, source, stop);
}

absl::StatusOr<HierarchyCache::Ptr> HierarchyCache::Build(const TriangleMesh& mesh_O,
                                                          const HierarchyOptions& options) {
  ASSIGN_OR_RETURN(MeshHierarchy h, MeshHierarchy::Build(mesh_O, options));
  return std::make_shared<const MeshHierarchy>(std::move(h));
}

}  // namespace graspd::server
