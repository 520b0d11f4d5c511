#include "core/search/support_table.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/quality/grasp_quality.h"

namespace graspd {

void SupportTable::Reset(const std::vector<int32_t>& faces) {
  faces_ = faces;
  num_dirs_ = 0;
  values_.clear();
}

int SupportTable::LocalIndex(int32_t face) const {
  return static_cast<int>(std::lower_bound(faces_.begin(), faces_.end(), face) - faces_.begin());
}

void SupportTable::AddDirection(const Vec6& u, LevelObjective& objective) {
  if (full() || std::abs(u.squaredNorm() - 1.0) > 1e-6) return;
  for (int32_t face : faces_) values_.push_back(SupportValue(objective.FaceWrenches(face), u));
  ++num_dirs_;
}

// min over directions of max over the contacts, newest directions first. A minimum does not
// depend on the order it is taken in, so with or without the early exit the value is the same
// double; the exit is a template parameter so that the hill climb's bound has no extra branch.
template <bool kStopBelowFloor>
double SupportTable::MinOverDirections(const int* local, int m, double floor) const {
  double bound = std::numeric_limits<double>::infinity();
  const size_t stride = faces_.size();
  for (int d = num_dirs_ - 1; d >= 0; --d) {
    const double* row = values_.data() + static_cast<size_t>(d) * stride;
    double h = row[local[0]];
    for (int i = 1; i < m; ++i) h = std::max(h, row[local[i]]);
    bound = std::min(bound, h);
    if (kStopBelowFloor && bound < floor) return bound;
  }
  return bound;
}

double SupportTable::UpperBound(const int* local, int m) const {
  return MinOverDirections<false>(local, m, 0.0);
}

double SupportTable::UpperBoundUnlessBelow(const int* local, int m, double floor) const {
  return MinOverDirections<true>(local, m, floor);
}

}  // namespace graspd
