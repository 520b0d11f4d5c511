// ViewerBundle() of a graspctl built without the viewer (GRASPD_BUILD_VIEWER=OFF).
#include "client/graspctl/viewer_bundle.h"

namespace graspd::cli {

std::string_view ViewerBundle() { return {}; }

}  // namespace graspd::cli
