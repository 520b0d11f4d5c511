# client/: the C++ client library of the graspd service, and graspctl, the command-line tool
# (offline subcommands on the core library, and subcommands that talk to a server).

find_package(gRPC CONFIG REQUIRED)

# graspd::client: talks to graspd.v1.GraspPlanner. It links the core value types and their proto
# conversions, and the mesh-id hash, but neither the solver nor the mesh readers (no CGAL, no
# assimp): tests/build/link_dependencies_test checks that it stays so.
add_library(graspd_client STATIC graspd_client/mesh_source.cc graspd_client/graspd_client.cc)
target_link_libraries(graspd_client PUBLIC graspd_core_types graspd_proto_conversions graspd_proto
  graspd_content_hash gRPC::grpc++ absl::status absl::statusor absl::span)
graspd_include_root(graspd_client)
graspd_set_warnings(graspd_client)
add_library(graspd::client ALIAS graspd_client)

# The HTML viewer (three.js) compiled into graspctl, or a stub (GRASPD_BUILD_VIEWER=OFF).
add_subdirectory(viewer)

add_library(graspctl_lib STATIC
  graspctl/command_line.cc graspctl/output.cc graspctl/result_json.cc graspctl/solver_flags.cc
  graspctl/quality_command.cc graspctl/plan_command.cc graspctl/remote_commands.cc
  graspctl/html_page.cc graspctl/view_command.cc
  graspctl/batch_manifest.cc graspctl/batch_results.cc graspctl/batch_progress.cc
  graspctl/batch_planners.cc graspctl/batch_command.cc)
target_link_libraries(graspctl_lib PUBLIC graspd_core graspd_client graspd_plan_certification
  nlohmann_json::nlohmann_json
  absl::str_format graspd_viewer_bundle)
graspd_include_root(graspctl_lib)
graspd_set_warnings(graspctl_lib)

add_executable(graspctl graspctl/main.cc)
target_link_libraries(graspctl PRIVATE graspctl_lib)
graspd_set_warnings(graspctl)

# Clients in other languages, each with a ctest that runs it against a real graspd.
foreach(language python node)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${language}/CMakeLists.txt)
    add_subdirectory(${language})
  endif()
endforeach()
