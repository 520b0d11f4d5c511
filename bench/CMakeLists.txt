# Benchmarks print numbers; they are never timed tests. See bench/README.md for figures.

add_library(graspd_bench_support STATIC bench_meshes.cc)
target_link_libraries(graspd_bench_support PUBLIC graspd_mesh)
target_compile_definitions(graspd_bench_support PRIVATE GRASPD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
graspd_include_root(graspd_bench_support)
graspd_set_warnings(graspd_bench_support)

# Fast Q_mu evaluator vs the qhull oracle (core/quality).
add_executable(quality_benchmark quality_benchmark.cc)
target_link_libraries(quality_benchmark PRIVATE benchmark::benchmark graspd_qhull_oracle
  graspd_test_support)
graspd_set_warnings(quality_benchmark)

# meshoptimizer's simplifier (Debian's libmeshoptimizer-dev), measured against the hierarchy's
# own (hierarchy_benchmark, solver_benchmark --simplifier); benchmarks only.
find_package(meshoptimizer CONFIG REQUIRED)
add_library(graspd_bench_meshopt STATIC meshopt_simplification.cc)
target_link_libraries(graspd_bench_meshopt PUBLIC graspd_common
  PRIVATE graspd_cgal meshoptimizer::meshoptimizer)
graspd_include_root(graspd_bench_meshopt)
graspd_set_warnings(graspd_bench_meshopt)

add_executable(solver_benchmark solver_benchmark.cc)
target_link_libraries(solver_benchmark PRIVATE graspd_core graspd_bench_support
  graspd_bench_meshopt)
graspd_set_warnings(solver_benchmark)

# 2..8 contacts: the automatic neighbourhood against K-contact moves and the full product.
add_executable(contacts_benchmark contacts_benchmark.cc)
target_link_libraries(contacts_benchmark PRIVATE graspd_core graspd_bench_support)
graspd_set_warnings(contacts_benchmark)

# Two soft fingers against three point contacts (and two point contacts), same seeds.
add_executable(soft_finger_benchmark soft_finger_benchmark.cc)
target_link_libraries(soft_finger_benchmark PRIVATE graspd_core graspd_bench_support)
graspd_set_warnings(soft_finger_benchmark)

# Quality against time: sampling, single runs, restarts and budget planning on the same seeds.
add_executable(quality_time_benchmark quality_time_benchmark.cc)
target_link_libraries(quality_time_benchmark PRIVATE graspd_core graspd_bench_support
  nlohmann_json::nlohmann_json)
graspd_set_warnings(quality_time_benchmark)

# The coarse search alone: level chosen, tuples evaluated, median time (core/search).
add_executable(coarse_search_benchmark coarse_search_benchmark.cc)
target_link_libraries(coarse_search_benchmark PRIVATE graspd_core graspd_bench_support)
graspd_set_warnings(coarse_search_benchmark)

# The certified upper bound on the best reachable Q against time (core/certificate).
add_executable(optimality_bound_benchmark optimality_bound_benchmark.cc)
target_link_libraries(optimality_bound_benchmark PRIVATE graspd_core graspd_bench_support)
graspd_set_warnings(optimality_bound_benchmark)

# Best-known answers per bundled mesh and bound (tests/data/best_known.json is its output).
add_executable(best_known best_known.cc)
target_link_libraries(best_known PRIVATE graspd_core graspd_bench_support
  nlohmann_json::nlohmann_json)
graspd_set_warnings(best_known)

# Mesh hierarchy build times and scaling (core/hierarchy); see the usage at the top of the file.
add_executable(hierarchy_benchmark hierarchy_benchmark.cc)
target_link_libraries(hierarchy_benchmark PRIVATE graspd_hierarchy graspd_cgal graspd_bench_support
  graspd_bench_meshopt)
target_compile_definitions(hierarchy_benchmark PRIVATE GRASPD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
graspd_set_warnings(hierarchy_benchmark)

# The gRPC service against the core library: spawns the real graspd binary on free ports (see
# the usage at the top of the file). Needs the binary built, hence the dependency.
# Imported targets are directory-scoped: server/'s find_package does not reach here.
find_package(gRPC CONFIG REQUIRED)
add_executable(service_benchmark service_benchmark.cc)
target_link_libraries(service_benchmark PRIVATE graspd_service graspd_proto gRPC::grpc++
  graspd_core graspd_bench_support)
target_compile_definitions(service_benchmark PRIVATE GRASPD_BINARY="$<TARGET_FILE:graspd>"
  GRASPD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(service_benchmark graspd)
graspd_set_warnings(service_benchmark)

# graspd-load, the load-test harness, and its smoke test.
add_subdirectory(load)

# The paper's Sec. V experiments, figures and RESULTS.md (bench/paper/run.sh).
add_subdirectory(paper)
