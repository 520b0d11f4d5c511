// Cheap upper bounds on Q for many grasps built from one set of faces.
//
// For any unit direction u, Q(g) <= h_g(u) = max over g's wrenches of <u, w>, and h_g(u) is the
// max over g's contacts of that face's own support value. Tabulating each face's support value
// for a few directions makes the bound of a candidate cost m * |D| comparisons, with no hull.
#pragma once

#include <cstdint>
#include <vector>

#include "core/common/eigen_types.h"
#include "core/search/level_objective.h"

namespace graspd {

class SupportTable {
 public:
  // Every full evaluation's witness is worth keeping: on the bunny, 12 directions left ~17,000
  // full evaluations per run, 256 leave ~500 (bench/README.md). Rows grow as directions come.
  static constexpr int kMaxDirections = 256;

  // Starts over for `faces` (sorted ascending, distinct), with no directions.
  void Reset(const std::vector<int32_t>& faces);
  // Position of `face` in the sorted face list. @pre face was in Reset's list.
  int LocalIndex(int32_t face) const;

  bool full() const { return num_dirs_ == kMaxDirections; }
  int num_directions() const { return num_dirs_; }
  // Tabulates the support values of every face for unit direction u (ignored when full or
  // when u is not a unit vector, e.g. the zero witness of a flat hull).
  void AddDirection(const Vec6& u, LevelObjective& objective);

  // min over directions of max over the contacts' faces (local indices); +inf with none.
  double UpperBound(const int* local, int m) const;
  // UpperBound, or a value below `floor` as soon as the bound is known to be below it (the
  // newest directions first: in a best-first search they are the likeliest to prune).
  double UpperBoundUnlessBelow(const int* local, int m, double floor) const;

 private:
  template <bool kStopBelowFloor>
  double MinOverDirections(const int* local, int m, double floor) const;

  std::vector<int32_t> faces_;
  std::vector<double> values_;  // [direction][face]
  int num_dirs_ = 0;
};

}  // namespace graspd
