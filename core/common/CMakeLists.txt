add_library(graspd_common INTERFACE)
target_link_libraries(graspd_common INTERFACE Eigen3::Eigen absl::status absl::statusor absl::strings
  absl::span)
