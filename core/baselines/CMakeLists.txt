# The paper's baselines, in the same library as the method so that comparisons are fair.
add_library(graspd_baselines STATIC random_sampling.cc fingertip_closing.cc)
target_link_libraries(graspd_baselines PUBLIC graspd_search)
graspd_include_root(graspd_baselines)
graspd_set_warnings(graspd_baselines)
