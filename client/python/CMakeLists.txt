# graspd_python_stubs: the Python messages and gRPC stubs of the client in graspd_client/,
# generated into ${GRASPD_PYTHON_STUBS_DIR} at build time (never committed):
#   graspd/v1/graspd_pb2.py, graspd/v1/graspd_pb2_grpc.py   (import graspd.v1.graspd_pb2)
#   health_pb2.py, health_pb2_grpc.py                      (import health_pb2)
# The health stubs are generated from inside their folder so that they are top-level modules:
# a generated grpc/ package would shadow the real grpc module. The folder is stored on the
# target as the property GRASPD_PYTHON_STUBS_DIR, for the tests.

find_program(GRASPD_PROTOC protoc REQUIRED)
find_program(GRASPD_GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)

set(GRASPD_PYTHON_STUBS_DIR ${CMAKE_BINARY_DIR}/client/python/stubs)
set(graspd_proto_root ${PROJECT_SOURCE_DIR}/proto)
set(graspd_health_dir ${graspd_proto_root}/grpc/health/v1)
set(graspd_python_stubs
  ${GRASPD_PYTHON_STUBS_DIR}/graspd/v1/graspd_pb2.py
  ${GRASPD_PYTHON_STUBS_DIR}/graspd/v1/graspd_pb2_grpc.py
  ${GRASPD_PYTHON_STUBS_DIR}/health_pb2.py
  ${GRASPD_PYTHON_STUBS_DIR}/health_pb2_grpc.py)
set(graspd_protoc_python
  ${GRASPD_PROTOC} --python_out=${GRASPD_PYTHON_STUBS_DIR}
  --grpc_python_out=${GRASPD_PYTHON_STUBS_DIR}
  --plugin=protoc-gen-grpc_python=${GRASPD_GRPC_PYTHON_PLUGIN})

add_custom_command(
  OUTPUT ${graspd_python_stubs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GRASPD_PYTHON_STUBS_DIR}
  COMMAND ${graspd_protoc_python} -I ${graspd_proto_root}
    ${graspd_proto_root}/graspd/v1/graspd.proto
  COMMAND ${graspd_protoc_python} -I ${graspd_health_dir} ${graspd_health_dir}/health.proto
  DEPENDS ${graspd_proto_root}/graspd/v1/graspd.proto ${graspd_health_dir}/health.proto
  COMMENT "Generating the Python gRPC stubs"
  VERBATIM)
add_custom_target(graspd_python_stubs ALL DEPENDS ${graspd_python_stubs})
set_target_properties(graspd_python_stubs PROPERTIES
  GRASPD_PYTHON_STUBS_DIR ${GRASPD_PYTHON_STUBS_DIR})
