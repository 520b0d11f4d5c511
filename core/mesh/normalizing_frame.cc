#include "core/mesh/normalizing_frame.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/common/huge_page_vector.h"

namespace graspd {
namespace {

// Whether some face references each vertex (out-of-range references are ignored).
std::vector<bool> UsedVertices(const TriangleMesh& mesh) {
  std::vector<bool> used(mesh.vertices.size(), false);
  for (const auto& f : mesh.faces) {
    for (int32_t v : f) {
      if (v >= 0 && static_cast<size_t>(v) < used.size()) used[v] = true;
    }
  }
  return used;
}

// +0.0 turns -0.0 into +0.0, so that the two compare and sort as one position.
std::array<double, 3> Position(const Vec3& p) { return {p.x() + 0.0, p.y() + 0.0, p.z() + 0.0}; }

// The distinct used positions in ascending (x, y, z) order: the order their mean is summed in.
std::vector<Vec3> DistinctUsedPositions(const TriangleMesh& mesh, const std::vector<bool>& used) {
  std::vector<std::array<double, 3>> points;
  points.reserve(mesh.vertices.size());
  for (size_t v = 0; v < used.size(); ++v) {
    if (used[v]) points.push_back(Position(mesh.vertices[v]));
  }
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  std::vector<Vec3> out;
  out.reserve(points.size());
  for (const auto& p : points) out.emplace_back(p[0], p[1], p[2]);
  return out;
}

// An unsigned image of a double whose order is the doubles' order (finite or infinite; not
// NaN, and -0.0 must already be +0.0).
uint64_t OrderKey(double d) {
  const uint64_t bits = std::bit_cast<uint64_t>(d);
  return (bits >> 63) != 0 ? ~bits : bits | (uint64_t{1} << 63);
}

struct KeyedVertex {
  uint64_t key;
  int32_t vertex;
};

// Stable least-significant-digit radix sort by key: O(n) where std::sort of the positions
// was most of the frame's time on a 1.1M-face mesh. Digits all items share are skipped.
void SortByKey(HugePageVector<KeyedVertex>& items) {
  constexpr int kDigitBits = 11;
  constexpr int kDigits = (64 + kDigitBits - 1) / kDigitBits;
  constexpr size_t kBuckets = size_t{1} << kDigitBits;
  std::vector<std::array<uint32_t, kBuckets>> counts(kDigits);
  for (const KeyedVertex& item : items) {
    for (int d = 0; d < kDigits; ++d) ++counts[d][(item.key >> (d * kDigitBits)) & (kBuckets - 1)];
  }
  HugePageVector<KeyedVertex> scratch(items.size());
  for (int d = 0; d < kDigits; ++d) {
    const size_t first_digit = (items[0].key >> (d * kDigitBits)) & (kBuckets - 1);
    if (counts[d][first_digit] == items.size()) continue;
    uint32_t start = 0;
    for (uint32_t& c : counts[d]) start += std::exchange(c, start);
    for (const KeyedVertex& item : items) {
      scratch[counts[d][(item.key >> (d * kDigitBits)) & (kBuckets - 1)]++] = item;
    }
    items.swap(scratch);
  }
}

// Sum and count of the distinct used positions, summed in ascending (x, y, z) order as
// DistinctUsedPositions lists them (the same doubles): sorted by x in linear time, then the
// runs of equal x (few on real meshes) by (y, z).
void SumDistinctUsedPositions(const TriangleMesh& mesh, const std::vector<bool>& used, Vec3* sum,
                              size_t* count) {
  HugePageVector<KeyedVertex> by_x;
  by_x.reserve(mesh.vertices.size());
  for (size_t v = 0; v < used.size(); ++v) {
    if (used[v]) {
      by_x.push_back({OrderKey(mesh.vertices[v].x() + 0.0), static_cast<int32_t>(v)});
    }
  }
  *sum = Vec3::Zero();
  *count = 0;
  if (by_x.empty()) return;
  SortByKey(by_x);
  std::vector<std::array<double, 3>> run;
  for (size_t i = 0; i < by_x.size();) {
    size_t j = i + 1;
    while (j < by_x.size() && by_x[j].key == by_x[i].key) ++j;
    run.clear();
    for (size_t k = i; k < j; ++k) run.push_back(Position(mesh.vertices[by_x[k].vertex]));
    if (run.size() > 1) {
      std::sort(run.begin(), run.end());
      run.erase(std::unique(run.begin(), run.end()), run.end());
    }
    for (const auto& p : run) *sum += Vec3(p[0], p[1], p[2]);
    *count += run.size();
    i = j;
  }
}

bool AllUsedFinite(const TriangleMesh& mesh, const std::vector<bool>& used) {
  for (size_t v = 0; v < used.size(); ++v) {
    if (used[v] && !mesh.vertices[v].allFinite()) return false;
  }
  return true;
}

}  // namespace

NormalizingFrame ComputeNormalizingFrame(const TriangleMesh& mesh) {
  NormalizingFrame frame;
  const std::vector<bool> used = UsedVertices(mesh);
  double max_sq = 0.0;
  if (AllUsedFinite(mesh, used)) {
    Vec3 sum;
    size_t count = 0;
    SumDistinctUsedPositions(mesh, used, &sum, &count);
    if (count == 0) return frame;
    frame.center = sum / static_cast<double>(count);
    // The farthest position: a maximum, so any order and repeats give the same double.
    for (size_t v = 0; v < used.size(); ++v) {
      if (!used[v]) continue;
      const auto p = Position(mesh.vertices[v]);
      max_sq = std::max(max_sq, (Vec3(p[0], p[1], p[2]) - frame.center).squaredNorm());
    }
  } else {
    // NaN or infinite coordinates: the comparison sort's order, whatever it makes of them.
    const std::vector<Vec3> points = DistinctUsedPositions(mesh, used);
    if (points.empty()) return frame;
    Vec3 sum = Vec3::Zero();
    for (const Vec3& p : points) sum += p;
    frame.center = sum / static_cast<double>(points.size());
    for (const Vec3& p : points) max_sq = std::max(max_sq, (p - frame.center).squaredNorm());
  }
  const double scale = std::sqrt(max_sq);
  // The precondition says scale > 0; a single-point mesh keeps scale 1 rather than divide by 0.
  frame.scale = (scale > 0.0 && std::isfinite(scale)) ? scale : 1.0;
  return frame;
}

TriangleMesh TransformToNormalized(const TriangleMesh& mesh, const NormalizingFrame& frame) {
  TriangleMesh out;
  out.faces = mesh.faces;
  out.vertices.reserve(mesh.vertices.size());
  for (const Vec3& p : mesh.vertices) out.vertices.push_back(frame.ToNormalized(p));
  return out;
}

}  // namespace graspd
