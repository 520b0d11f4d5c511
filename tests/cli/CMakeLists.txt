# graspctl as a process (in-process planning, files, flags): integration.
graspd_add_test(graspctl_test SOURCES graspctl_test.cc LIBS graspd_test_support LABELS integration)
target_compile_definitions(graspctl_test PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(graspctl_test graspctl)

# graspctl's server subcommands against a real graspd.
graspd_add_test(graspctl_remote_test SOURCES graspctl_remote_test.cc
  LIBS graspd_test_support graspd_test_process TIMEOUT 180)
target_compile_definitions(graspctl_remote_test PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(graspctl_remote_test graspctl)
# graspctl with --tls-ca/--tls-cert/--tls-key/--token-file against a graspd with mutual TLS.
graspd_add_test(graspctl_tls_test SOURCES graspctl_tls_test.cc
  LIBS graspd_test_support graspd_test_process TIMEOUT 120)
target_compile_definitions(graspctl_tls_test PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>"
  GRASPD_MAKE_TEST_CERTS="${PROJECT_SOURCE_DIR}/tests/make_test_certs.sh")
add_dependencies(graspctl_tls_test graspctl)

# The README's main job (scripts/run-demo.sh is scripts/demo.sh after set-up and build): the
# server starts, the bunny is planned through the client, every level streams in.
add_test(NAME demo_main_job_test COMMAND ${PROJECT_SOURCE_DIR}/scripts/run-demo.sh)
set_tests_properties(demo_main_job_test PROPERTIES LABELS integration
  ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}" TIMEOUT 120
  PASS_REGULAR_EXPRESSION "SERVING\n.*level 4/4.*level 0/4.*mesh uploaded, hierarchy built.*best run 0: faces [0-9]+ [0-9]+ [0-9]+  Q 0\\.[0-9]+.* force-closed.*rpc=Plan [^\n]*status=OK"
  FAIL_REGULAR_EXPRESSION "graspctl [a-z]+: |demo: ")
