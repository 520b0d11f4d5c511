# Unit tests per core concept (tests/core/<concept>/) and CLI tests (tests/cli/).
set(GRASPD_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/tests/data")

# graspd_add_test(NAME SOURCES a.cc b.cc LIBS lib1 lib2 [TIMEOUT seconds] [LABELS l1 l2])
# Label `tsan`: the tests the tsan preset runs under ThreadSanitizer. Only code synchronised with
# std:: primitives qualifies: Debian's abseil is not built with TSan, so absl::Mutex (server/) is
# invisible to it and every access under one is reported as a race.
function(graspd_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE GRASPD_TEST_DATA_DIR="${GRASPD_TEST_DATA_DIR}")
  graspd_set_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

add_library(graspd_test_support STATIC test_support.cc)
target_link_libraries(graspd_test_support PUBLIC graspd_core nlohmann_json::nlohmann_json)
target_compile_definitions(graspd_test_support PUBLIC GRASPD_TEST_DATA_DIR="${GRASPD_TEST_DATA_DIR}")
graspd_set_warnings(graspd_test_support)

# A real graspd process for integration tests (tests/graspd_process.h).
add_library(graspd_test_process STATIC graspd_process.cc)
target_link_libraries(graspd_test_process PUBLIC GTest::gtest)
target_compile_definitions(graspd_test_process PUBLIC GRASPD_BINARY="$<TARGET_FILE:graspd>")
add_dependencies(graspd_test_process graspd)
graspd_set_warnings(graspd_test_process)

add_subdirectory(core)
add_subdirectory(cli)
add_subdirectory(viewer)
add_subdirectory(client)
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(clients)

# Style: every C++ file is formatted with the checked-in .clang-format.
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  file(GLOB_RECURSE GRASPD_CXX_SOURCES CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/core/*.h ${PROJECT_SOURCE_DIR}/core/*.cc
    ${PROJECT_SOURCE_DIR}/client/*.h ${PROJECT_SOURCE_DIR}/client/*.cc
    ${PROJECT_SOURCE_DIR}/tests/*.h ${PROJECT_SOURCE_DIR}/tests/*.cc
    ${PROJECT_SOURCE_DIR}/bench/*.h ${PROJECT_SOURCE_DIR}/bench/*.cc
    ${PROJECT_SOURCE_DIR}/proto/*.h ${PROJECT_SOURCE_DIR}/proto/*.cc
    ${PROJECT_SOURCE_DIR}/server/*.h ${PROJECT_SOURCE_DIR}/server/*.cc)
  add_test(NAME clang_format COMMAND ${CLANG_FORMAT} --dry-run -Werror ${GRASPD_CXX_SOURCES})
endif()
