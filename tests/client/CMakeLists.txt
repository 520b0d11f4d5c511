# The C++ client library (client/graspd_client) against a real graspd process.
graspd_add_test(graspd_client_test SOURCES graspd_client_test.cc
  LIBS graspd_client graspd_test_process graspd_test_support TIMEOUT 180)
