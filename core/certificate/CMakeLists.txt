add_library(graspd_certificate STATIC cluster_tree.cc cluster_bounds.cc optimality_bound.cc)
    target_link_libraries(graspd_certificate PUBLIC graspd_search graspd_quality graspd_mesh)
        graspd_include_root(graspd_certificate)
        graspd_set_warnings(graspd_certificate)
