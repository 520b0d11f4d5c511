# tests for core/common
graspd_add_test(content_hash_test SOURCES content_hash_test.cc LIBS graspd_content_hash)
