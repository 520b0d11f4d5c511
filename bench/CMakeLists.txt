# Benchmarks print numbers; they are never timed tests. See bench/README.md for figures.

add_library(graspd_bench_support STATIC bench_meshes.cc)
target_link_libraries(graspd_bench_support PUBLIC graspd_mesh)
target_compile_definitions(graspd_bench_support PRIVATE GRASPD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
graspd_set_warnings(graspd_bench_support)

# Fast Q_mu evaluator vs the qhull oracle (core/quality).
add_executable(quality_benchmark quality_benchmark.cc)
target_link_libraries(quality_benchmark PRIVATE benchmark::benchmark graspd_qhull_oracle
  graspd_test_support)
graspd_set_warnings(quality_benchmark)

add_executable(solver_benchmark solver_benchmark.cc)
target_link_libraries(solver_benchmark PRIVATE graspd_core graspd_bench_support)
graspd_set_warnings(solver_benchmark)

# Mesh hierarchy build times and scaling (core/hierarchy); see the usage at the top of the file.
add_executable(hierarchy_benchmark hierarchy_benchmark.cc)
target_link_libraries(hierarchy_benchmark PRIVATE graspd_hierarchy graspd_cgal graspd_bench_support)
target_compile_definitions(hierarchy_benchmark PRIVATE GRASPD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
graspd_set_warnings(hierarchy_benchmark)
