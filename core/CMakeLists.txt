# core/: the method as a plain library. No gRPC or protobuf here.
# One library target per concept folder; graspd::core bundles them for users.
add_subdirectory(common)

# graspd::core_types: the values that cross the service's edge (mesh formats, the solver's and
# the objective's parameters with their validation, the solver's reports), compiled from the
# folders that own them. No CGAL, assimp, quality or solver code: the clients and the proto
# conversions link this, not graspd::core. Every core library below links it.
add_library(graspd_core_types STATIC
  mesh/mesh_format.cc quality/friction_model.cc quality/objective_parameters.cc
  search/solver_parameters.cc search/solver_reports.cc)
target_link_libraries(graspd_core_types PUBLIC graspd_common)
graspd_include_root(graspd_core_types)
graspd_set_warnings(graspd_core_types)
add_library(graspd::core_types ALIAS graspd_core_types)

add_subdirectory(cgal)
add_subdirectory(mesh)
add_subdirectory(quality)
add_subdirectory(hierarchy)
add_subdirectory(search)
add_subdirectory(baselines)
add_subdirectory(certificate)

add_library(graspd_core INTERFACE)
target_link_libraries(graspd_core INTERFACE graspd_core_types
  graspd_mesh graspd_quality graspd_hierarchy graspd_search graspd_baselines graspd_certificate)
add_library(graspd::core ALIAS graspd_core)
