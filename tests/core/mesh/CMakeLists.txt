# tests for core/mesh (loading, formats, validation, orientation)
add_library(graspd_mesh_test_util STATIC mesh_test_util.cc)
target_link_libraries(graspd_mesh_test_util PUBLIC graspd_mesh graspd_test_support GTest::gtest
  PRIVATE assimp::assimp)
graspd_include_root(graspd_mesh_test_util)
graspd_set_warnings(graspd_mesh_test_util)

graspd_add_test(mesh_format_test SOURCES mesh_format_test.cc LIBS graspd_mesh)
graspd_add_test(mesh_loader_reference_test SOURCES mesh_loader_reference_test.cc
  LIBS graspd_mesh graspd_test_support)
graspd_add_test(mesh_loader_formats_test SOURCES mesh_loader_formats_test.cc
  LIBS graspd_mesh_test_util assimp::assimp)
graspd_add_test(mesh_loader_obj_test SOURCES mesh_loader_obj_test.cc
  LIBS graspd_mesh_test_util)
graspd_add_test(mesh_loader_errors_test SOURCES mesh_loader_errors_test.cc
  LIBS graspd_mesh_test_util assimp::assimp)
graspd_add_test(mesh_orientation_test SOURCES mesh_orientation_test.cc
  LIBS graspd_mesh_test_util graspd_cgal)
graspd_add_test(gltf_checks_test SOURCES gltf_checks_test.cc LIBS graspd_mesh graspd_mesh_gltf)
add_subdirectory(io)
graspd_add_test(fuzz_seed_replay_test SOURCES fuzz_seed_replay_test.cc
  LIBS graspd_mesh graspd_test_support)
graspd_add_test(placement_exactness_test SOURCES placement_exactness_test.cc
  LIBS graspd_mesh graspd_search graspd_hierarchy_test_meshes)
graspd_add_test(mesh_loader_gzip_test SOURCES mesh_loader_gzip_test.cc
  LIBS graspd_mesh_test_util graspd_test_support)
