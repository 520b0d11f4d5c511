# server/: the transport-independent parts of the graspd service (content hashing, the
# blob-store interface, the mesh store, the hierarchy cache, the worker pool). No gRPC here;
# the gRPC shell links this target.
find_package(OpenSSL REQUIRED)

add_library(graspd_server_core STATIC
  content_hash.cc memory_blob_store.cc hierarchy_cache.cc mesh_store.cc worker_pool.cc)
target_link_libraries(graspd_server_core
  PUBLIC graspd_core absl::synchronization absl::flat_hash_map absl::status absl::statusor
    absl::strings Threads::Threads
  PRIVATE OpenSSL::Crypto)
graspd_set_warnings(graspd_server_core)
add_library(graspd::server_core ALIAS graspd_server_core)
