# Unit tests per core concept (tests/core/<concept>/) and CLI tests (tests/cli/).
set(GRASPD_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/tests/data")

# Test tiers, as ctest labels (README "Tests"; `ctest -L unit`, `-LE slow`, ...):
#   unit         in one process, no server: core/, the server's parts, proto, style;
#   integration  starts a server or processes: graspd (a real process, or in the test's own
#                through the server library), graspctl, the clients in other languages;
#   slow         a minute or more even on an idle machine (long randomised comparisons, the
#                paper experiments): the quick tier (scripts/test.sh --quick) leaves them out,
#                and they run once, in the release preset, not again under ASan.
# Every test is unit or integration; slow comes on top.
# Label `tsan`: the tests the tsan preset runs under ThreadSanitizer. Only code synchronised with
# std:: primitives qualifies: Debian's abseil is not built with TSan, so absl::Mutex (server/) is
# invisible to it and every access under one is reported as a race.
#
# graspd_add_test(NAME SOURCES a.cc b.cc LIBS lib1 lib2 [TIMEOUT seconds] [LABELS l1 l2]
#                 [SLOW_MATCHING regex])
# A test that links graspd_test_process (a real graspd) or graspd_test_in_process (graspd in
# the test's process) is integration, any other unit unless LABELS says integration. SLOW_MATCHING labels slow those of its GoogleTest cases whose full
# name matches (LABELS slow: all of them).
function(graspd_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT;SLOW_MATCHING" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT "integration" IN_LIST ARG_LABELS)
    if("graspd_test_process" IN_LIST ARG_LIBS OR "graspd_test_in_process" IN_LIST ARG_LIBS)
      list(APPEND ARG_LABELS integration)
    else()
      list(APPEND ARG_LABELS unit)
    endif()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock)
  graspd_set_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ARG_TIMEOUT})
  # gtest_discover_tests flattens a list-valued property (LABELS "tsan;unit" would become two
  # properties): label the discovered tests from a ctest include file that runs after its own.
  set(labels_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
  file(WRITE "${labels_file}" "if(${name}_TESTS)
  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${ARG_LABELS}\")
endif()
")
  if(ARG_SLOW_MATCHING)
    file(APPEND "${labels_file}" "foreach(test IN LISTS ${name}_TESTS)
  if(test MATCHES \"${ARG_SLOW_MATCHING}\")
    set_tests_properties(\${test} PROPERTIES LABELS \"${ARG_LABELS};slow\")
  endif()
endforeach()
")
  endif()
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_file}")
endfunction()

add_library(graspd_test_support STATIC test_support.cc)
target_link_libraries(graspd_test_support PUBLIC graspd_core nlohmann_json::nlohmann_json
  PRIVATE ZLIB::ZLIB)
# Absolute paths reach one file each (test_support.cc, graspd_process.cc), not every test: an
# absolute path in a -D defeats the compiler cache across clones (scripts/compiler-cache.sh).
target_compile_definitions(graspd_test_support PRIVATE GRASPD_TEST_DATA_DIR="${GRASPD_TEST_DATA_DIR}")
graspd_include_root(graspd_test_support)
graspd_set_warnings(graspd_test_support)

# A real graspd process for integration tests (tests/graspd_process.h).
add_library(graspd_test_process STATIC graspd_process.cc)
target_link_libraries(graspd_test_process PUBLIC GTest::gtest)
target_compile_definitions(graspd_test_process PRIVATE GRASPD_BINARY="$<TARGET_FILE:graspd>")
add_dependencies(graspd_test_process graspd)
graspd_include_root(graspd_test_process)
graspd_set_warnings(graspd_test_process)

# graspd in the test's process, through the server library (tests/in_process_graspd.h).
add_library(graspd_test_in_process STATIC in_process_graspd.cc)
target_link_libraries(graspd_test_in_process PUBLIC graspd_server GTest::gtest
  absl::synchronization)
graspd_include_root(graspd_test_in_process)
graspd_set_warnings(graspd_test_in_process)

add_subdirectory(core)
add_subdirectory(cli)
add_subdirectory(viewer)
add_subdirectory(client)
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(clients)
add_subdirectory(build)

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
  set_tests_properties(clang_format PROPERTIES LABELS unit)
endif()
