# tests for core/mesh/io (the OBJ, PLY, STL and OFF readers and the soup -> mesh step)
graspd_add_test(decimal_numbers_test SOURCES decimal_numbers_test.cc LIBS graspd_mesh_io)
graspd_add_test(text_lines_test SOURCES text_lines_test.cc LIBS graspd_mesh_io)
graspd_add_test(soup_to_mesh_test SOURCES soup_to_mesh_test.cc LIBS graspd_mesh_io)
