# core/mesh/gltf: glTF and GLB, the two formats still read with assimp (behind the structure
# checks that keep inputs assimp 5.2 mishandles away from it). assimp is linked here only.
add_library(graspd_mesh_gltf STATIC gltf_checks.cc gltf_reader.cc)
target_link_libraries(graspd_mesh_gltf PUBLIC graspd_mesh_io absl::status absl::statusor
  absl::strings PRIVATE absl::str_format assimp::assimp nlohmann_json::nlohmann_json)
graspd_include_root(graspd_mesh_gltf)
graspd_set_warnings(graspd_mesh_gltf)
