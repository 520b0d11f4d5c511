# End-to-end tests of real clients (Python, Node, buf curl) against a real graspd, each through
# with_server.sh. One .cmake file per client, so each stays in its own file.
set(GRASPD_WITH_SERVER ${CMAKE_CURRENT_SOURCE_DIR}/with_server.sh)
foreach(client python node buf_curl)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${client}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${client}.cmake)
  endif()
endforeach()
