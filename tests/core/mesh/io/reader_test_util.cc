#include "tests/core/mesh/io/reader_test_util.h"

#include <cstring>
#include <iomanip>

namespace graspd::testing {

std::vector<std::vector<int32_t>> Polygons(const PolygonSoup& soup) {
  std::vector<std::vector<int32_t>> out;
  for (int64_t i = 0; i < soup.num_polygons(); ++i) {
    const auto polygon = soup.polygon(i);
    out.emplace_back(polygon.begin(), polygon.end());
  }
  return out;
}

::testing::AssertionResult SameSoup(const PolygonSoup& a, const PolygonSoup& b) {
  if (a.vertices.size() != b.vertices.size()) {
    return ::testing::AssertionFailure()
           << a.vertices.size() << " vs " << b.vertices.size() << " vertices";
  }
  for (size_t v = 0; v < a.vertices.size(); ++v) {
    if (std::memcmp(a.vertices[v].data(), b.vertices[v].data(), 3 * sizeof(double)) != 0) {
      return ::testing::AssertionFailure()
             << std::setprecision(17) << "vertex " << v << ": " << a.vertices[v].x() << " "
             << a.vertices[v].y() << " " << a.vertices[v].z() << " vs " << b.vertices[v].x() << " "
             << b.vertices[v].y() << " " << b.vertices[v].z();
    }
  }
  if (Polygons(a) != Polygons(b)) return ::testing::AssertionFailure() << "polygons differ";
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult WellFormed(const PolygonSoup& soup) {
  if (soup.polygon_starts.empty() || soup.polygon_starts.front() != 0 ||
      soup.polygon_starts.back() != static_cast<int64_t>(soup.corners.size())) {
    return ::testing::AssertionFailure() << "polygon_starts do not span the corners";
  }
  for (size_t i = 1; i < soup.polygon_starts.size(); ++i) {
    if (soup.polygon_starts[i] < soup.polygon_starts[i - 1]) {
      return ::testing::AssertionFailure() << "polygon_starts descend at " << i;
    }
  }
  for (int32_t v : soup.corners) {
    if (v < 0 || v >= static_cast<int32_t>(soup.vertices.size())) {
      return ::testing::AssertionFailure() << "corner index " << v << " out of range";
    }
  }
  for (const Vec3& p : soup.vertices) {
    if (!p.allFinite()) return ::testing::AssertionFailure() << "non-finite vertex";
  }
  return ::testing::AssertionSuccess();
}

}  // namespace graspd::testing
