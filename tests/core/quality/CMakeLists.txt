# tests for core/quality
graspd_add_test(quality_vectors_test SOURCES quality_vectors_test.cc
  LIBS graspd_qhull_oracle graspd_test_support)
# Tens of thousands of random grasps against qhull, in shards: slow (once, in the release run).
graspd_add_test(quality_oracle_comparison_test SOURCES oracle_comparison_test.cc
  LIBS graspd_qhull_oracle graspd_test_support TIMEOUT 300 LABELS slow)
graspd_add_test(quality_properties_test SOURCES quality_properties_test.cc
  LIBS graspd_qhull_oracle graspd_test_support)
graspd_add_test(soft_finger_test SOURCES soft_finger_test.cc LIBS graspd_quality
  graspd_test_support)
