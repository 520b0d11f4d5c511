add_library(graspd_search STATIC
  level_objective.cc support_table.cc hill_climbing.cc kmeans.cc
  initialization.cc multilevel_solver.cc executor.cc restarts.cc coarse_search.cc budget_planner.cc)
target_link_libraries(graspd_search PUBLIC graspd_core_types graspd_hierarchy graspd_quality absl::flat_hash_map
  Threads::Threads)
graspd_include_root(graspd_search)
graspd_set_warnings(graspd_search)
