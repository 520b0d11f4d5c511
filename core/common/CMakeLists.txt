add_library(graspd_common INTERFACE)
target_link_libraries(graspd_common INTERFACE Eigen3::Eigen absl::status absl::statusor absl::strings
  absl::span)
graspd_include_root(graspd_common)

# The mesh-id convention (SHA-256 of the bytes): the server stores uploads under it and clients
# compute ids with it, so it lives here, below both.
find_package(OpenSSL REQUIRED)
add_library(graspd_content_hash STATIC content_hash.cc)
target_link_libraries(graspd_content_hash PUBLIC absl::strings PRIVATE OpenSSL::Crypto)
graspd_include_root(graspd_content_hash)
graspd_set_warnings(graspd_content_hash)
