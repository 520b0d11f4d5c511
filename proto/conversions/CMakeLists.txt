# graspd_proto_conversions (graspd::proto_conversions): graspd.v1 messages <-> the core value
# types (graspd::core_types), both ways, in one place: the client turns parameters into
# requests and replies into reports with it, the server requests into parameters and reports
# into replies. No solver, CGAL or assimp behind it.
add_library(graspd_proto_conversions STATIC value_conversions.cc)
target_link_libraries(graspd_proto_conversions PUBLIC graspd_core_types graspd_proto
  absl::status absl::statusor absl::strings)
graspd_include_root(graspd_proto_conversions)
graspd_set_warnings(graspd_proto_conversions)
add_library(graspd::proto_conversions ALIAS graspd_proto_conversions)
