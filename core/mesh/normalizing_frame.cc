#include "core/mesh/normalizing_frame.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace graspd {
namespace {

// The distinct positions (exact coordinate equality) of the vertices some face references.
std::vector<Vec3> DistinctUsedPositions(const TriangleMesh& mesh) {
  std::vector<bool> used(mesh.vertices.size(), false);
  for (const auto& f : mesh.faces) {
    for (int32_t v : f) {
      if (v >= 0 && static_cast<size_t>(v) < used.size()) used[v] = true;
    }
  }
  std::vector<std::array<double, 3>> points;
  points.reserve(mesh.vertices.size());
  for (size_t v = 0; v < used.size(); ++v) {
    if (!used[v]) continue;
    const Vec3& p = mesh.vertices[v];
    // +0.0 turns -0.0 into +0.0, so that the two compare and sort as one position.
    points.push_back({p.x() + 0.0, p.y() + 0.0, p.z() + 0.0});
  }
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  std::vector<Vec3> out;
  out.reserve(points.size());
  for (const auto& p : points) out.emplace_back(p[0], p[1], p[2]);
  return out;
}

}  // namespace

NormalizingFrame ComputeNormalizingFrame(const TriangleMesh& mesh) {
  NormalizingFrame frame;
  const std::vector<Vec3> points = DistinctUsedPositions(mesh);
  if (points.empty()) return frame;
  Vec3 sum = Vec3::Zero();
  for (const Vec3& p : points) sum += p;
  frame.center = sum / static_cast<double>(points.size());
  double max_sq = 0.0;
  for (const Vec3& p : points) max_sq = std::max(max_sq, (p - frame.center).squaredNorm());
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
