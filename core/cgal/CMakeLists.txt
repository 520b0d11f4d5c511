# The only target that sees CGAL: each .cc here is slow to compile, so keep it to these two.
add_library(graspd_cgal STATIC orientation.cc quadric_simplification.cc)
target_link_libraries(graspd_cgal PUBLIC graspd_common PRIVATE CGAL::CGAL)
graspd_include_root(graspd_cgal)
graspd_set_warnings(graspd_cgal)
