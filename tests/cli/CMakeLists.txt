graspd_add_test(graspctl_test SOURCES graspctl_test.cc LIBS graspd_test_support)
target_compile_definitions(graspctl_test PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(graspctl_test graspctl)
