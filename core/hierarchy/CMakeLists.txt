add_library(graspd_hierarchy STATIC face_matcher.cc mesh_hierarchy.cc hierarchy_serialization.cc
  edge_collapse.cc)
target_link_libraries(graspd_hierarchy PUBLIC graspd_mesh PRIVATE graspd_cgal nanoflann::nanoflann
  Threads::Threads)
graspd_include_root(graspd_hierarchy)
graspd_set_warnings(graspd_hierarchy)
