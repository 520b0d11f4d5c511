graspd_add_test(proto_roundtrip_test SOURCES proto_roundtrip_test.cc LIBS graspd::proto)
# The shared conversions between graspd.v1 and the core value types (proto/conversions).
graspd_add_test(value_conversions_test SOURCES value_conversions_test.cc
  LIBS graspd_proto_conversions)
