add_library(graspd_quality STATIC contact_wrenches.cc grasp_quality.cc objective.cc)
target_link_libraries(graspd_quality PUBLIC graspd_common graspd_core_types)
graspd_include_root(graspd_quality)
graspd_set_warnings(graspd_quality)

# The qhull oracle: linked by tests and benchmarks only, never by the solver.
add_library(graspd_qhull_oracle STATIC qhull_quality.cc)
target_link_libraries(graspd_qhull_oracle PUBLIC graspd_quality PRIVATE Qhull::qhull_r)
graspd_include_root(graspd_qhull_oracle)
graspd_set_warnings(graspd_qhull_oracle)
