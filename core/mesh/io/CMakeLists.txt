# core/mesh/io: our own readers of the four simple formats (OBJ, PLY, STL, OFF), each giving a
# polygon soup, and the shared step from a soup to a TriangleMesh. No assimp, no CGAL.
add_library(graspd_mesh_io STATIC
  decimal_numbers.cc text_lines.cc compressed_input.cc
  obj_reader.cc ply_reader.cc stl_reader.cc off_reader.cc
  soup_to_mesh.cc)
target_link_libraries(graspd_mesh_io PUBLIC graspd_common absl::status absl::statusor
  absl::strings absl::span PRIVATE ZLIB::ZLIB)
graspd_include_root(graspd_mesh_io)
graspd_set_warnings(graspd_mesh_io)
