# tests for core/mesh/io (the OBJ, PLY, STL and OFF readers and the soup -> mesh step)
add_library(graspd_mesh_io_test_util STATIC soup_writers.cc reader_test_util.cc)
target_link_libraries(graspd_mesh_io_test_util PUBLIC graspd_mesh_io GTest::gtest)
graspd_include_root(graspd_mesh_io_test_util)
graspd_set_warnings(graspd_mesh_io_test_util)

graspd_add_test(decimal_numbers_test SOURCES decimal_numbers_test.cc LIBS graspd_mesh_io)
graspd_add_test(text_lines_test SOURCES text_lines_test.cc LIBS graspd_mesh_io)
graspd_add_test(soup_to_mesh_test SOURCES soup_to_mesh_test.cc LIBS graspd_mesh_io)
graspd_add_test(obj_reader_test SOURCES obj_reader_test.cc LIBS graspd_mesh_io_test_util)
graspd_add_test(ply_reader_test SOURCES ply_reader_test.cc LIBS graspd_mesh_io_test_util)
graspd_add_test(stl_reader_test SOURCES stl_reader_test.cc LIBS graspd_mesh_io_test_util)
graspd_add_test(off_reader_test SOURCES off_reader_test.cc LIBS graspd_mesh_io_test_util)
graspd_add_test(bundled_meshes_test SOURCES bundled_meshes_test.cc
  LIBS graspd_mesh_io graspd_mesh graspd_test_support nlohmann_json::nlohmann_json)
graspd_add_test(round_trip_test SOURCES round_trip_test.cc
  LIBS graspd_mesh_io_test_util graspd_test_support)
