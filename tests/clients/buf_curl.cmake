# buf curl against a real graspd with no .proto files, only server reflection
# (buf_curl_test.sh): health, the service list, a Plan on an inline mesh. buf is the pinned npm
# package of tools/buf; the script installs it there first if it is missing (needs npm).
add_test(NAME buf_curl_reflection_test
  COMMAND ${GRASPD_WITH_SERVER} $<TARGET_FILE:graspd> -- bash tests/clients/buf_curl_test.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(buf_curl_reflection_test PROPERTIES LABELS integration TIMEOUT 300)
