# core/: the method as a plain library. No gRPC or protobuf here.
# One library target per concept folder; graspd::core bundles them for users.
add_subdirectory(common)
add_subdirectory(cgal)
add_subdirectory(mesh)
add_subdirectory(quality)
add_subdirectory(hierarchy)
add_subdirectory(search)
add_subdirectory(baselines)
add_subdirectory(certificate)

add_library(graspd_core INTERFACE)
target_link_libraries(graspd_core INTERFACE
  graspd_mesh graspd_quality graspd_hierarchy graspd_search graspd_baselines graspd_certificate)
add_library(graspd::core ALIAS graspd_core)
