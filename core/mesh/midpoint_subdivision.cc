#include "core/mesh/midpoint_subdivision.h"

#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace graspd {

TriangleMesh SubdivideMidpoint(const TriangleMesh& mesh) {
  TriangleMesh out;
  out.vertices = mesh.vertices;
  out.faces.reserve(mesh.faces.size() * 4);
  std::unordered_map<uint64_t, int32_t> mid;
  mid.reserve(mesh.faces.size() * 2);
  auto midpoint = [&](int32_t a, int32_t b) {
    const uint64_t key =
        (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
    auto [it, inserted] = mid.emplace(key, 0);
    if (inserted) {
      it->second = static_cast<int32_t>(out.vertices.size());
      out.vertices.push_back(0.5 * (mesh.vertices[a] + mesh.vertices[b]));
    }
    return it->second;
  };
  for (const auto& f : mesh.faces) {
    const int32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
    out.faces.push_back({f[0], ab, ca});
    out.faces.push_back({ab, f[1], bc});
    out.faces.push_back({ca, bc, f[2]});
    out.faces.push_back({ab, bc, ca});
  }
  return out;
}

}  // namespace graspd
