// The HTML viewer's JavaScript (client/viewer: three.js + the viewer, one IIFE), compiled into
// graspctl at build time so the pages it writes are self-contained and work offline.
#pragma once

#include <string_view>

namespace graspd::cli {

// The bundle, or "" when graspctl was built without the viewer (GRASPD_BUILD_VIEWER=OFF, e.g.
// the container image, which has no npm).
std::string_view ViewerBundle();

}  // namespace graspd::cli
