# graspd-load: the load-test harness (bench/README.md, "Load (graspd-load)"), and its CI smoke
# run against a real graspd (tests/clients/with_server.sh).
add_executable(graspd-load graspd_load.cc)
target_link_libraries(graspd-load PRIVATE graspd_client graspd_proto gRPC::grpc++
  nlohmann_json::nlohmann_json absl::strings)
target_compile_definitions(graspd-load PRIVATE
  GRASPD_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot_load.py")
graspd_set_warnings(graspd-load)

if(GRASPD_BUILD_TESTS)
  # ~3 s closed loop, 4 streams, on spot; checks the JSON and the PNG (smoke_test.py).
  add_test(NAME graspd_load_smoke
    COMMAND ${PROJECT_SOURCE_DIR}/tests/clients/with_server.sh $<TARGET_FILE:graspd> --workers 2
      --queue 4 -- ${CMAKE_CURRENT_SOURCE_DIR}/smoke_test.sh $<TARGET_FILE:graspd-load>
      ${PROJECT_SOURCE_DIR}/tests/data/meshes/spot.obj ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  set_tests_properties(graspd_load_smoke PROPERTIES LABELS integration TIMEOUT 120)
endif()
