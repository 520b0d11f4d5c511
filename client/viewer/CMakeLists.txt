# graspd_viewer_bundle: the HTML viewer's JavaScript (client/viewer/src + three.js, bundled by
# esbuild into one IIFE) as a C++ library graspctl links, so `graspctl plan --html` and
# `graspctl view` write self-contained pages. See client/viewer/README.md.
#
# GRASPD_BUILD_VIEWER (default ON when node and npm are found): OFF builds a graspctl whose
# ViewerBundle() is empty and whose --html fails with a message (the container image: no npm).
find_program(GRASPD_NODE_EXECUTABLE node)
find_program(GRASPD_NPM_EXECUTABLE npm)
if(GRASPD_NODE_EXECUTABLE AND GRASPD_NPM_EXECUTABLE)
  set(graspd_viewer_default ON)
else()
  set(graspd_viewer_default OFF)
endif()
option(GRASPD_BUILD_VIEWER "Bundle the HTML viewer into graspctl (needs node and npm)"
  ${graspd_viewer_default})

if(NOT GRASPD_BUILD_VIEWER)
  message(STATUS "graspd: HTML viewer off (GRASPD_BUILD_VIEWER=OFF): graspctl --html disabled")
  add_library(graspd_viewer_bundle STATIC viewer_bundle_disabled.cc)
  graspd_include_root(graspd_viewer_bundle)
  graspd_set_warnings(graspd_viewer_bundle)
  return()
endif()
if(NOT GRASPD_NODE_EXECUTABLE OR NOT GRASPD_NPM_EXECUTABLE)
  message(FATAL_ERROR "GRASPD_BUILD_VIEWER=ON needs node and npm (scripts/bootstrap.sh installs "
    "them), or configure with -DGRASPD_BUILD_VIEWER=OFF")
endif()

# 1. The pinned npm packages (package-lock.json) into client/viewer/node_modules, once: the same
#    script scripts/bootstrap.sh runs, a no-op when they are already there.
set(viewer_npm_stamp ${CMAKE_CURRENT_BINARY_DIR}/npm-ci.stamp)
add_custom_command(OUTPUT ${viewer_npm_stamp}
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/install-npm-deps.sh client/viewer
  COMMAND ${CMAKE_COMMAND} -E touch ${viewer_npm_stamp}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
    ${PROJECT_SOURCE_DIR}/scripts/install-npm-deps.sh
  COMMENT "viewer: npm ci (three, esbuild)" VERBATIM)

# 2. esbuild: one self-contained bundle, and the same bytes as C++ (raw-string chunks).
file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.js)
set(viewer_js ${CMAKE_CURRENT_BINARY_DIR}/graspd-viewer.js)
set(viewer_cc ${CMAKE_CURRENT_BINARY_DIR}/viewer_bundle.cc)
add_custom_command(OUTPUT ${viewer_js} ${viewer_cc}
  COMMAND ${GRASPD_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/build.mjs ${viewer_js}
    ${viewer_cc}
  DEPENDS ${viewer_sources} ${CMAKE_CURRENT_SOURCE_DIR}/tools/build.mjs ${viewer_npm_stamp}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "viewer: esbuild bundle -> graspd-viewer.js, viewer_bundle.cc" VERBATIM)
add_custom_target(graspd_viewer DEPENDS ${viewer_js} ${viewer_cc})

add_library(graspd_viewer_bundle STATIC ${viewer_cc})
add_dependencies(graspd_viewer_bundle graspd_viewer)
target_compile_definitions(graspd_viewer_bundle INTERFACE GRASPD_HAVE_VIEWER=1)
graspd_include_root(graspd_viewer_bundle)
graspd_set_warnings(graspd_viewer_bundle)
