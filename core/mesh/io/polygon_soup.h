// What every mesh reader of core/mesh/io/ produces: positions and polygons exactly as the file
// has them, before triangulation, joining or validation (soup_to_mesh.h does those).
#pragma once

#include <cstdint>
#include <vector>

#include "absl/types/span.h"
#include "core/common/eigen_types.h"

namespace graspd {

// Polygons are stored flat (one index array and the offset where each polygon starts) so that a
// file of a million faces costs two allocations, not a million.
struct PolygonSoup {
  std::vector<Vec3> vertices;              // in file order, as the file's numbers (doubles)
  std::vector<int32_t> corners;            // 0-based vertex indices of every polygon, in order
  std::vector<int64_t> polygon_starts{0};  // polygon i is corners[starts[i], starts[i + 1])

  int64_t num_polygons() const { return static_cast<int64_t>(polygon_starts.size()) - 1; }
  absl::Span<const int32_t> polygon(int64_t i) const {
    return absl::MakeConstSpan(corners).subspan(polygon_starts[i],
                                                polygon_starts[i + 1] - polygon_starts[i]);
  }
  // Closes the polygon made of the corners appended since the previous call.
  void EndPolygon() { polygon_starts.push_back(static_cast<int64_t>(corners.size())); }
};

}  // namespace graspd
