add_subdirectory(io)
add_subdirectory(gltf)

# The loader reads OBJ, PLY, STL and OFF with graspd_mesh_io and glTF/GLB with graspd_mesh_gltf
# (the only target that links assimp).
add_library(graspd_mesh STATIC
  mesh_loader.cc normalizing_frame.cc face_adjacency.cc contact_surface.cc
  midpoint_subdivision.cc)
target_link_libraries(graspd_mesh PUBLIC graspd_common graspd_core_types
  PRIVATE graspd_cgal graspd_mesh_io graspd_mesh_gltf)
graspd_include_root(graspd_mesh)
graspd_set_warnings(graspd_mesh)
