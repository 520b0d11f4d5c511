add_subdirectory(io)

add_library(graspd_mesh STATIC
  mesh_format.cc mesh_loader.cc gltf_checks.cc normalizing_frame.cc face_adjacency.cc contact_surface.cc
  midpoint_subdivision.cc)
target_link_libraries(graspd_mesh PUBLIC graspd_common PRIVATE graspd_cgal assimp::assimp nlohmann_json::nlohmann_json)
graspd_set_warnings(graspd_mesh)
