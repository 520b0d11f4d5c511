// Q_mu computed from the full convex hull by qhull: the test oracle and benchmark baseline
// for QualityEvaluator. Not used by the solver.
#pragma once

#include <optional>

#include "absl/types/span.h"
#include "core/common/eigen_types.h"

namespace graspd {

struct QhullQualityResult {
  double q = 0.0;  // hull_margin if it is > kForceClosureMargin, else 0
  // The origin's signed distance to the nearest facet plane (negative outside);
  // nullopt when the hull is not full-dimensional.
  std::optional<double> hull_margin;
};

// Thread-safe (each call owns its qhull instance). Slow: about 0.6 ms for 24 wrenches.
QhullQualityResult QhullQuality(absl::Span<const Vec6> wrenches);

}  // namespace graspd
