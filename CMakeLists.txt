cmake_minimum_required(VERSION 3.25)
project(graspd VERSION 0.1.0 LANGUAGES CXX)

# graspd: stable point-contact grasp planning on triangle meshes (Hang et al. 2014),
# as an embeddable C++ library (core/), a CLI (client/) and, later, a gRPC service (server/).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GRASPD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRASPD_TSAN "Build with ThreadSanitizer (the tsan preset: the tests labelled tsan)" OFF)
option(GRASPD_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GRASPD_BUILD_BENCHMARKS "Build the benchmarks" ON)

# Warnings are errors for our own code only (targets call graspd_set_warnings).
# g++ 12 flags designated initializers that leave fields at their defaults
# (`{.seed = 1}`), which is how options structs are meant to be used, so that one is off.
function(graspd_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wno-missing-field-initializers)
  # clang (the fuzz build) does not know g++-only groups named in `#pragma GCC diagnostic`.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    target_compile_options(${target} PRIVATE -Wno-unknown-warning-option)
  endif()
endfunction()

# Every include is rooted at the repository top: #include "core/common/triangle_mesh.h". There
# is no directory-wide include path: each library of ours declares the root for itself and for
# the targets that link it, so a target reaches our headers only through a target it links.
function(graspd_include_root target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  else()
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  endif()
endfunction()

if(GRASPD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GRASPD_TSAN)
  if(GRASPD_SANITIZE)
    message(FATAL_ERROR "GRASPD_TSAN and GRASPD_SANITIZE cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# libFuzzer targets (tests/fuzz/, scripts/fuzz.sh): clang only; every target is built with
# ASan + UBSan and libFuzzer's coverage instrumentation. Not part of the normal build.
option(GRASPD_FUZZ "Build the libFuzzer targets in tests/fuzz (clang)" OFF)
if(GRASPD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GRASPD_FUZZ=ON needs clang (CXX=clang++): libFuzzer is part of clang")
  endif()
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED CONFIG)
find_package(absl REQUIRED CONFIG)
find_package(assimp REQUIRED CONFIG)
find_package(CGAL REQUIRED CONFIG)
find_package(nanoflann REQUIRED CONFIG)
find_package(Qhull REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # gzip uploads (core/mesh/io/compressed_input)

add_subdirectory(core)
add_subdirectory(proto)
add_subdirectory(client)
add_subdirectory(server)

if(GRASPD_BUILD_TESTS)
  find_package(GTest REQUIRED CONFIG)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(GRASPD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(GRASPD_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED CONFIG)
  add_subdirectory(bench)
endif()
