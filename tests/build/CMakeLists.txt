# link_dependencies_test: the client library and the load generator stay free of the solver's
# heavy dependencies (README, "Targets"): neither graspd::client nor graspd-load links CGAL,
# assimp, gmp or mpfr, nor a core library that does. Two checks, either failing the test:
# - the link closure CMake computes for them (below), every target and library reachable
#   through LINK_LIBRARIES / INTERFACE_LINK_LIBRARIES, written at generate time;
# - ldd on graspd-load (what it really loads) and on client_link_probe, an executable that links
#   graspd::client alone (everything it declares).

# Linked with --no-as-needed (this toolchain drops unused shared libraries: graspd-load with
# graspd_core linked loads no gmp), so that its ldd lists every shared library graspd::client
# brings, used or not.
add_executable(client_link_probe client_link_probe.cc)
target_link_libraries(client_link_probe PRIVATE graspd::client)
target_link_options(client_link_probe PRIVATE LINKER:--no-as-needed)
graspd_set_warnings(client_link_probe)

# Appends to the list `out` every entry reachable from `entries` (targets by name, aliases
# resolved, then what they link), depth first; an entry already in `out` is not walked again.
# Imported targets found in another directory (gRPC::grpc++, protobuf::libprotobuf) are not
# visible here: they are listed but not walked (neither links CGAL or assimp).
function(graspd_link_closure entries out)
  set(result ${${out}})
  foreach(entry IN LISTS entries)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" entry "${entry}")
    if(entry STREQUAL "" OR entry IN_LIST result)
      continue()
    endif()
    if(TARGET ${entry})
      get_target_property(aliased ${entry} ALIASED_TARGET)
      if(aliased)
        set(entry ${aliased})
      endif()
      if(entry IN_LIST result)
        continue()
      endif()
      list(APPEND result ${entry})
      get_target_property(linked ${entry} INTERFACE_LINK_LIBRARIES)
      if(linked)
        graspd_link_closure("${linked}" result)
      endif()
    else()
      list(APPEND result ${entry})
    endif()
  endforeach()
  set(${out} ${result} PARENT_SCOPE)
endfunction()

function(graspd_write_link_closures output)
  set(checked graspd_client)
  if(TARGET graspd-load)
    list(APPEND checked graspd-load)
  endif()
  set(content "")
  foreach(target IN LISTS checked)
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "EXECUTABLE")
      get_target_property(linked ${target} LINK_LIBRARIES)
    else()
      get_target_property(linked ${target} INTERFACE_LINK_LIBRARIES)
    endif()
    set(closure "")
    graspd_link_closure("${linked}" closure)
    foreach(entry IN LISTS closure)
      string(APPEND content "${target}: ${entry}\n")
    endforeach()
  endforeach()
  file(GENERATE OUTPUT ${output} CONTENT "${content}")
endfunction()
# After every directory has defined its targets (bench/ comes after tests/); the deferred call
# runs in the top directory, so the output path is fixed here.
set(link_closures ${CMAKE_CURRENT_BINARY_DIR}/link_closures.txt)
cmake_language(EVAL CODE "cmake_language(DEFER DIRECTORY \"${PROJECT_SOURCE_DIR}\"
  CALL graspd_write_link_closures \"${link_closures}\")")

set(link_checked_binaries $<TARGET_FILE:client_link_probe>)
if(GRASPD_BUILD_BENCHMARKS)
  list(APPEND link_checked_binaries $<TARGET_FILE:graspd-load>)
endif()
add_test(NAME link_dependencies_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/link_dependencies_test.sh
    ${link_closures} ${link_checked_binaries})
set_tests_properties(link_dependencies_test PROPERTIES LABELS unit TIMEOUT 60)
