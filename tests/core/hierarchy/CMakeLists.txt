# tests for core/hierarchy (and the per-level mesh parts it builds on)
add_library(graspd_hierarchy_test_meshes STATIC test_meshes.cc)
target_link_libraries(graspd_hierarchy_test_meshes PUBLIC graspd_test_support)
graspd_include_root(graspd_hierarchy_test_meshes)
graspd_set_warnings(graspd_hierarchy_test_meshes)

graspd_add_test(hierarchy_mesh_parts_test SOURCES mesh_parts_test.cc
  LIBS graspd_mesh graspd_hierarchy_test_meshes)
# Label tsan: also run under ThreadSanitizer (the two-halves simplification runs on two threads).
graspd_add_test(quadric_simplification_test SOURCES quadric_simplification_test.cc
  LIBS graspd_cgal graspd_mesh graspd_hierarchy_test_meshes LABELS tsan)
graspd_add_test(mesh_hierarchy_test SOURCES mesh_hierarchy_test.cc
  LIBS graspd_hierarchy graspd_hierarchy_test_meshes)
graspd_add_test(hierarchy_serialization_test SOURCES hierarchy_serialization_test.cc
  LIBS graspd_hierarchy graspd_hierarchy_test_meshes)
