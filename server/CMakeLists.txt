# server/: the transport-independent parts of the graspd service (the blob-store interface, the
# mesh store, the hierarchy cache, the worker pool). No gRPC here; the gRPC shell links this
# target. The mesh-id hash they store uploads under is core/common's graspd_content_hash.
find_package(OpenSSL REQUIRED)

add_library(graspd_server_core STATIC
  memory_blob_store.cc hierarchy_cache.cc mesh_store.cc worker_pool.cc)
target_link_libraries(graspd_server_core
  PUBLIC graspd_core graspd_content_hash absl::synchronization absl::flat_hash_map absl::status
    absl::statusor absl::strings Threads::Threads)
graspd_include_root(graspd_server_core)
graspd_set_warnings(graspd_server_core)
add_library(graspd::server_core ALIAS graspd_server_core)

# Certifying a planned answer (PlanRequest.certify, graspctl plan --certify): core types only,
# so the service and graspctl's in-process plan share it.
add_library(graspd_plan_certification STATIC plan_certification.cc)
target_link_libraries(graspd_plan_certification PUBLIC graspd_core absl::status absl::statusor
  absl::strings)
graspd_include_root(graspd_plan_certification)
graspd_set_warnings(graspd_plan_certification)

# The Plan and EvaluateGrasp pipelines on messages and core types, without gRPC (tests run
# them directly), with the message conversions, the request log and the counters they use.
add_library(graspd_server_pipeline STATIC proto_conversions.cc plan_pipeline.cc
  evaluate_pipeline.cc service_common.cc request_log.cc server_stats.cc)
target_link_libraries(graspd_server_pipeline
  PUBLIC graspd_server_core graspd_plan_certification graspd_proto graspd_proto_conversions
    absl::str_format absl::flat_hash_map)
graspd_include_root(graspd_server_pipeline)
graspd_set_warnings(graspd_server_pipeline)
add_library(graspd::server_pipeline ALIAS graspd_server_pipeline)

# The gRPC shell: the GraspPlanner service (callback API), one reactor per RPC in rpc/.
find_package(gRPC CONFIG REQUIRED)
add_library(graspd_service STATIC grasp_planner_service.cc rpc/service_context.cc
  rpc/upload_mesh.cc rpc/plan.cc rpc/evaluate_grasp.cc rpc/get_mesh.cc rpc/get_server_stats.cc
  security.cc listen_address.cc)
target_link_libraries(graspd_service
  PUBLIC graspd_server_pipeline graspd_proto gRPC::grpc++ absl::str_format
    PRIVATE OpenSSL::Crypto absl::flat_hash_map)
graspd_include_root(graspd_service)
graspd_set_warnings(graspd_service)
add_library(graspd::service ALIAS graspd_service)

# The Redis-backed BlobStore shared by replicas (graspd --redis); hiredis 0.14 ships a config
# file without imported targets.
find_package(Hiredis 0.14 REQUIRED CONFIG)
add_library(graspd_redis_store STATIC redis_blob_store.cc)
target_include_directories(graspd_redis_store SYSTEM PRIVATE ${HIREDIS_INCLUDE_DIRS})
target_link_libraries(graspd_redis_store
  PUBLIC graspd_server_core absl::status absl::statusor absl::strings absl::str_format
    absl::synchronization PRIVATE ${HIREDIS_LIBRARIES})
graspd_include_root(graspd_redis_store)
graspd_set_warnings(graspd_redis_store)

# /metrics: GetServerStatsResponse as Prometheus text (pure), and the civetweb HTTP server
# that serves it (graspd --metrics_address). Debian's libcivetweb-dev ships a CMake config,
# but it also imports the civetweb binary of another package (civetweb), so it fails to load
# without that: find the header and library directly.
add_library(graspd_metrics_exposition STATIC metrics_exposition.cc)
target_link_libraries(graspd_metrics_exposition PUBLIC graspd_proto absl::strings)
graspd_include_root(graspd_metrics_exposition)
graspd_set_warnings(graspd_metrics_exposition)
find_path(CIVETWEB_INCLUDE_DIR civetweb.h)
find_library(CIVETWEB_LIBRARY civetweb)
if(NOT CIVETWEB_INCLUDE_DIR OR NOT CIVETWEB_LIBRARY)
  message(FATAL_ERROR "civetweb not found: apt-get install libcivetweb-dev (scripts/bootstrap.sh)")
endif()
add_library(graspd_metrics_http_server STATIC metrics_http_server.cc)
target_include_directories(graspd_metrics_http_server SYSTEM PRIVATE ${CIVETWEB_INCLUDE_DIR})
target_link_libraries(graspd_metrics_http_server PUBLIC absl::status absl::statusor
  PRIVATE ${CIVETWEB_LIBRARY} absl::strings Threads::Threads)
graspd_include_root(graspd_metrics_http_server)
graspd_set_warnings(graspd_metrics_http_server)

# The whole server (pool, caches, service, health, reflection, /metrics), started by graspd's
# main() and in-process by the tests.
add_library(graspd_server STATIC graspd_server.cc)
target_link_libraries(graspd_server
  PUBLIC graspd_service graspd_redis_store graspd_metrics_http_server
  PRIVATE graspd_metrics_exposition gRPC::grpc++_reflection absl::time)
graspd_include_root(graspd_server)
graspd_set_warnings(graspd_server)
add_library(graspd::server ALIAS graspd_server)

# graspd: the server binary (its flags, read and checked).
add_executable(graspd main.cc)
target_link_libraries(graspd PRIVATE graspd_server absl::flags absl::flags_parse
  absl::flags_usage)
graspd_set_warnings(graspd)
