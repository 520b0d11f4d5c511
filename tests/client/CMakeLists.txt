# The C++ client library (client/graspd_client) against a real graspd process.
graspd_add_test(graspd_client_test SOURCES graspd_client_test.cc
  LIBS graspd_client graspd_test_process graspd_test_support TIMEOUT 180)

# graspctl batch: its pieces (manifest, resume scan, retries, progress) on their own, and the
# command against real graspd processes (a server killed and restarted mid-batch included).
graspd_add_test(batch_pieces_test SOURCES batch_pieces_test.cc LIBS graspctl_lib TIMEOUT 60)
graspd_add_test(graspctl_batch_test SOURCES graspctl_batch_test.cc
  LIBS graspd_client graspd_test_process graspd_test_support TIMEOUT 300)
target_compile_definitions(graspctl_batch_test PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(graspctl_batch_test graspctl)
