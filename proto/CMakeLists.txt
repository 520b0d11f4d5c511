# graspd_proto (graspd::proto): C++ messages and gRPC stubs for every .proto under this folder.
#
# This folder is the proto root: imports and generated names are relative to it, so
#   #include "graspd/v1/graspd.grpc.pb.h"
#   #include "grpc/health/v1/health.pb.h"
# work for every target that links graspd::proto. The generated headers come in as SYSTEM
# includes and the generated sources are built without graspd_set_warnings: protoc's output is
# not ours to keep warning-free. linked_descriptors.cc is ours and is built with -Werror.
#
# CMake 3.25's protobuf_generate() passes `-I ${CMAKE_CURRENT_SOURCE_DIR}` and names outputs
# relative to that directory, which is why it is called here and not from another folder.

find_package(Protobuf REQUIRED)         # module mode: protobuf 3.21 ships no CMake config
find_package(gRPC CONFIG REQUIRED)      # gRPC::grpc++, gRPC::grpc_cpp_plugin

set(GRASPD_PROTO_FILES
  graspd/v1/graspd.proto
  grpc/health/v1/health.proto
)

add_library(graspd_proto STATIC ${GRASPD_PROTO_FILES} linked_descriptors.cc)
add_library(graspd::proto ALIAS graspd_proto)

protobuf_generate(
  TARGET graspd_proto
  LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(
  TARGET graspd_proto
  LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=\$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})

target_include_directories(graspd_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
graspd_include_root(graspd_proto)  # proto/linked_descriptors.h
target_link_libraries(graspd_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
set_source_files_properties(linked_descriptors.cc PROPERTIES
  COMPILE_OPTIONS "-Wall;-Wextra;-Werror;-Wno-missing-field-initializers")

# The two-way conversions between these messages and the core value types.
add_subdirectory(conversions)
