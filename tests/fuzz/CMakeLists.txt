# libFuzzer targets (GRASPD_FUZZ=ON, clang only; scripts/fuzz.sh builds and runs them).
# Every target of the build is compiled with -fsanitize=address,undefined (and
# fuzzer-no-link, so libFuzzer's coverage reaches the core and server code the fuzzers call);
# only the fuzzers themselves link libFuzzer's main. Debian's assimp, protobuf, gRPC, abseil
# are not instrumented: bugs inside them show up only as crashes, not as sanitizer reports.
#
#   mesh_upload_fuzzer: bytes -> MeshStore::Put (the upload path: load, validate, orient)
#                       -> a short MeshHierarchy for small valid meshes
#   request_fuzzer:     bytes -> PlanRequest / EvaluateGraspRequest / UploadMeshRequest
#                       -> the server's request conversions and checks -> solver / quality
#   {obj,ply,stl,off}_reader_fuzzer: bytes -> core/mesh/io's reader -> soup -> TriangleMesh

function(graspd_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE GRASPD_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  graspd_set_warnings(${name})
endfunction()

graspd_add_fuzzer(mesh_upload_fuzzer SOURCES mesh_upload_fuzzer.cc LIBS graspd_server_core)
graspd_add_fuzzer(request_fuzzer SOURCES request_fuzzer.cc LIBS graspd_service)

# One per reader of core/mesh/io (no assimp, no CGAL: thousands of executions a second).
foreach(format obj ply stl off)
  graspd_add_fuzzer(${format}_reader_fuzzer SOURCES ${format}_reader_fuzzer.cc LIBS graspd_mesh_io)
endforeach()
