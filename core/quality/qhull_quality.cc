#include "core/quality/qhull_quality.h"

#include <cstdio>
#include <limits>
#include <vector>

#include "core/quality/grasp_quality.h"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace graspd {
namespace {

// qhull writes its diagnostics (e.g. QH6154 for flat input) to errfile; a null errfile means
// stderr, so hand it /dev/null instead. One FILE shared by all threads (stdio locks it).
FILE* NullErrFile() {
  static FILE* const file = std::fopen("/dev/null", "w");
  return file;
}

}  // namespace

QhullQualityResult QhullQuality(absl::Span<const Vec6> wrenches) {
  QhullQualityResult result;
  if (wrenches.size() < 7) return result;  // cannot be full-dimensional in 6-D
  std::vector<coordT> points(wrenches.size() * 6);
  for (size_t i = 0; i < wrenches.size(); ++i) {
    for (int d = 0; d < 6; ++d) points[i * 6 + static_cast<size_t>(d)] = wrenches[i][d];
  }
  qhT qh_storage;
  qhT* qh = &qh_storage;
  QHULL_LIB_CHECK
  qh_zero(qh, NullErrFile());
  char options[] = "qhull Qt";
  const int exit_code =
      qh_new_qhull(qh, 6, static_cast<int>(wrenches.size()), points.data(),
                   /*ismalloc=*/False, options, /*outfile=*/nullptr, NullErrFile());
  if (exit_code == 0) {
    double margin = std::numeric_limits<double>::infinity();
    facetT* facet;
    FORALLfacets {
      // Facet plane: normal . x + offset = 0 with the hull on the negative side, so the
      // origin's signed distance (positive inside) is -offset.
      if (-facet->offset < margin) margin = -facet->offset;
    }
    result.hull_margin = margin;
    result.q = margin > kForceClosureMargin ? margin : 0.0;
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong;
  int totlong;
  qh_memfreeshort(qh, &curlong, &totlong);
  return result;
}

}  // namespace graspd
