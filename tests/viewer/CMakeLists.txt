# The HTML viewer: graspctl's --html / view (a gtest on the real binary) and, with the viewer
# built, a headless-Chromium screenshot of a page (skipped without chromium unless
# GRASPD_REQUIRE_CHROMIUM is set in the environment).
graspd_add_test(graspctl_html_test SOURCES graspctl_html_test.cc
  LIBS graspd_test_support graspd_test_process TIMEOUT 180)
target_compile_definitions(graspctl_html_test PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>"
  GRASPD_VIEWER_BUILT=$<BOOL:${GRASPD_BUILD_VIEWER}>)
add_dependencies(graspctl_html_test graspctl)

if(GRASPD_BUILD_VIEWER)
  add_test(NAME viewer_screenshot_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/viewer_screenshot_test.sh $<TARGET_FILE:graspctl>
      ${GRASPD_TEST_DATA_DIR}/meshes/spot.obj ${CMAKE_CURRENT_BINARY_DIR}/screenshots)
  set_tests_properties(viewer_screenshot_test PROPERTIES LABELS "integration;slow" SKIP_RETURN_CODE 77 TIMEOUT 240)
endif()
