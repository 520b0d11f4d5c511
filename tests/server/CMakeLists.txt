# tests for server/ (the transport-independent service parts)
graspd_add_test(server_content_hash_test SOURCES content_hash_test.cc LIBS graspd_server_core)
graspd_add_test(server_memory_blob_store_test SOURCES memory_blob_store_test.cc
  LIBS graspd_server_core)
graspd_add_test(server_hierarchy_cache_test SOURCES hierarchy_cache_test.cc
  LIBS graspd_server_core graspd_test_support TIMEOUT 120)
graspd_add_test(server_mesh_store_test SOURCES mesh_store_test.cc
  LIBS graspd_server_core graspd_test_support TIMEOUT 120)
graspd_add_test(server_worker_pool_test SOURCES worker_pool_test.cc LIBS graspd_server_core
  TIMEOUT 120)
graspd_add_test(server_request_log_test SOURCES request_log_test.cc LIBS graspd_service)
# Integration test: starts the real graspd binary and talks to it over gRPC.
graspd_add_test(server_grpc_service_test SOURCES grpc_service_test.cc
  LIBS graspd_service graspd_test_support graspd_test_process graspd_mesh_test_util TIMEOUT 180)
graspd_add_test(server_drain_gate_test SOURCES drain_gate_test.cc LIBS graspd_server_core)
