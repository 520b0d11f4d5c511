#include "core/search/support_table.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace graspd {

void SupportTable::Reset(const std::vector<int32_t>& faces) {
  faces_ = faces;
  num_dirs_ = 0;
  values_.assign(faces_.size() * kMaxDirections, 0.0);
}

int SupportTable::LocalIndex(int32_t face) const {
  return static_cast<int>(std::lower_bound(faces_.begin(), faces_.end(), face) - faces_.begin());
}

void SupportTable::AddDirection(const Vec6& u, LevelObjective& objective) {
  if (full() || std::abs(u.squaredNorm() - 1.0) > 1e-6) return;
  for (size_t i = 0; i < faces_.size(); ++i) {
    double best = -std::numeric_limits<double>::infinity();
    for (const Vec6& w : objective.FaceWrenches(faces_[i])) best = std::max(best, u.dot(w));
    values_[i * kMaxDirections + num_dirs_] = best;
  }
  ++num_dirs_;
}

double SupportTable::UpperBound(const int* local, int m) const {
  double bound = std::numeric_limits<double>::infinity();
  for (int d = 0; d < num_dirs_; ++d) {
    double h = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < m; ++i) h = std::max(h, values_[local[i] * kMaxDirections + d]);
    bound = std::min(bound, h);
  }
  return bound;
}

}  // namespace graspd
