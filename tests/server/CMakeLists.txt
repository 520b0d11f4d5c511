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
