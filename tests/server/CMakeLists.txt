# tests for server/ (the transport-independent service parts)
graspd_add_test(server_memory_blob_store_test SOURCES memory_blob_store_test.cc
  LIBS graspd_server_core)
graspd_add_test(server_hierarchy_cache_test SOURCES hierarchy_cache_test.cc
  LIBS graspd_server_core graspd_test_support TIMEOUT 120)
graspd_add_test(server_mesh_store_test SOURCES mesh_store_test.cc
  LIBS graspd_server_core graspd_test_support TIMEOUT 120)
graspd_add_test(server_worker_pool_test SOURCES worker_pool_test.cc LIBS graspd_server_core
  TIMEOUT 120)
# Certifying a planned answer (PlanRequest.certify) on core types, without a server.
graspd_add_test(server_plan_certification_test SOURCES plan_certification_test.cc
  LIBS graspd_plan_certification graspd_search_test_support TIMEOUT 300)
graspd_add_test(server_request_log_test SOURCES request_log_test.cc LIBS graspd_service)
# The Plan and EvaluateGrasp pipelines on the service's stores and pool, without gRPC.
graspd_add_test(server_plan_pipeline_test SOURCES plan_pipeline_test.cc
  LIBS graspd_server_pipeline graspd_test_support TIMEOUT 180)
graspd_add_test(server_evaluate_pipeline_test SOURCES evaluate_pipeline_test.cc
  LIBS graspd_server_pipeline graspd_test_support TIMEOUT 120)
graspd_add_test(server_listen_address_test SOURCES listen_address_test.cc LIBS graspd_service)
# Integration test: starts graspd (in-process through graspd_server; the real binary for the
# tests of signals and flags) and talks to it over gRPC.
graspd_add_test(server_grpc_service_test SOURCES grpc_service_test.cc
  LIBS graspd_test_in_process graspd_test_support graspd_test_process graspd_mesh_test_util
    TIMEOUT 180
  SLOW_MATCHING "^GrpcServiceBackpressureTest.ASlowReaderGetsEveryUpdate")
# PlanRequest.certify against graspd in-process.
graspd_add_test(server_plan_certify_test SOURCES plan_certify_test.cc
  LIBS graspd_test_in_process graspd_test_support TIMEOUT 300)
# TLS, mutual TLS and bearer tokens against the real graspd binary (certificates made at test
# time by tests/make_test_certs.sh with the openssl CLI).
graspd_add_test(server_tls_auth_test SOURCES tls_auth_test.cc
  LIBS graspd_client graspd_test_support graspd_test_process TIMEOUT 120)
target_compile_definitions(server_tls_auth_test PRIVATE
  GRASPD_MAKE_TEST_CERTS="${PROJECT_SOURCE_DIR}/tests/make_test_certs.sh")
graspd_add_test(server_security_test SOURCES security_test.cc LIBS graspd_service)
graspd_add_test(server_drain_gate_test SOURCES drain_gate_test.cc LIBS graspd_server_core
 )
# GetServerStats against the real graspd binary (counts, histograms, caches, RSS, stats log).
graspd_add_test(server_stats_test SOURCES server_stats_test.cc
  LIBS graspd_service graspd_client graspd_test_support graspd_test_process TIMEOUT 180)
# The Redis-backed shared cache (graspd --redis): the store and the caches on it, and graspd
# replicas sharing one Redis. They start their own redis-server on 127.0.0.1 (skipped if none).
find_package(Hiredis 0.14 REQUIRED CONFIG)
find_program(GRASPD_REDIS_SERVER redis-server)
graspd_add_test(server_redis_blob_store_test SOURCES redis_blob_store_test.cc
  LIBS graspd_redis_store graspd_test_support ${HIREDIS_LIBRARIES} TIMEOUT 120)
graspd_add_test(server_redis_replicas_test SOURCES redis_replicas_test.cc
  LIBS graspd_service graspd_test_support graspd_test_process ${HIREDIS_LIBRARIES} TIMEOUT 240)
foreach(redis_test server_redis_blob_store_test server_redis_replicas_test)
  target_include_directories(${redis_test} SYSTEM PRIVATE ${HIREDIS_INCLUDE_DIRS})
  if(GRASPD_REDIS_SERVER)
    target_compile_definitions(${redis_test} PRIVATE GRASPD_REDIS_SERVER="${GRASPD_REDIS_SERVER}")
  endif()
endforeach()
# The hostile-input corpus (tests/data/bad_inputs/cases.json) against the real graspd binary.
graspd_add_test(server_bad_input_corpus_test SOURCES bad_input_corpus_test.cc
  LIBS graspd_service graspd_test_support graspd_test_process TIMEOUT 300)
# Faults against the real graspd binary: killed clients, SIGTERM under load, upload floods,
# deadlines. One test kills a real graspctl process mid-stream.
graspd_add_test(server_fault_test SOURCES fault_test.cc
  LIBS graspd_service graspd_test_support graspd_test_process TIMEOUT 300)
target_compile_definitions(server_fault_test PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(server_fault_test graspctl)
# The planner's answer through graspd in-process: reach modes, work caps, budgets (issue 11).
graspd_add_test(server_plan_answer_test SOURCES plan_answer_test.cc
  LIBS graspd_test_in_process graspd_test_support TIMEOUT 300)
# Fair scheduling: a small plan behind a 10,000-restart plan on graspd in-process.
graspd_add_test(server_fair_scheduling_test SOURCES fair_scheduling_test.cc
  LIBS graspd_test_in_process graspd_test_support TIMEOUT 300)
# /metrics: the Prometheus text of GetServerStatsResponse (no server), and graspd
# --metrics_address scraped over a raw socket.
graspd_add_test(server_metrics_exposition_test SOURCES metrics_exposition_test.cc
  LIBS graspd_metrics_exposition)
graspd_add_test(server_metrics_http_test SOURCES metrics_http_test.cc
  LIBS graspd_service graspd_metrics_http_server graspd_client graspd_test_support
    graspd_test_process TIMEOUT 180)
