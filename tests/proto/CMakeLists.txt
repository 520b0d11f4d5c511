graspd_add_test(proto_roundtrip_test SOURCES proto_roundtrip_test.cc LIBS graspd::proto)
