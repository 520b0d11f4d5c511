#include "core/mesh/io/soup_to_mesh.h"

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"

namespace graspd {
namespace {

// The bits of a position, with -0 taken as +0 (the same point).
std::array<uint64_t, 3> PositionKey(const Vec3& p) {
  std::array<uint64_t, 3> key;
  for (int i = 0; i < 3; ++i) {
    const double x = p[i] == 0.0 ? 0.0 : p[i];
    std::memcpy(&key[i], &x, sizeof(double));
  }
  return key;
}

struct PositionHash {
  size_t operator()(const std::array<uint64_t, 3>& key) const {
    uint64_t h = 0x9E3779B97F4A7C15ull;
    for (uint64_t x : key) {
      h ^= x + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
      h *= 0xBF58476D1CE4E5B9ull;
    }
    return static_cast<size_t>(h ^ (h >> 31));
  }
};

absl::Status CheckCoordinates(const PolygonSoup& soup) {
  // Beyond this, squared distances and cross products lose all precision or overflow.
  constexpr double kMaxCoordinate = 1e15;
  for (size_t v = 0; v < soup.vertices.size(); ++v) {
    const Vec3& p = soup.vertices[v];
    if (!p.allFinite()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "vertex ", v, " (0-based, in file order) has a non-finite coordinate (", p.x(), ", ",
          p.y(), ", ", p.z(), "); every coordinate must be a finite number"));
    }
    if (p.cwiseAbs().maxCoeff() > kMaxCoordinate) {
      return absl::InvalidArgumentError(absl::StrCat(
          "vertex ", v, " (0-based, in file order) has a coordinate beyond +-1e15 (", p.x(), ", ",
          p.y(), ", ", p.z(), "); rescale the mesh (any unit works: the planner normalises it)"));
    }
  }
  return absl::OkStatus();
}

bool Degenerate(const TriangleMesh& mesh, const std::array<int32_t, 3>& f) {
  const Vec3 n =
      (mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
  const double area2 = n.squaredNorm();
  return area2 == 0.0 || !std::isfinite(area2);
}

absl::Status AllDegenerateError(const TriangleMesh& mesh, const std::vector<char>& used) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!used[v]) continue;
    lo = lo.cwiseMin(mesh.vertices[v]);
    hi = hi.cwiseMax(mesh.vertices[v]);
  }
  const Vec3 span = hi - lo;
  return absl::InvalidArgumentError(absl::StrCat(
      "all ", mesh.num_faces(),
      " faces are degenerate (zero area: repeated or collinear vertices); the mesh has no "
      "surface to grasp (its used vertices span ",
      span.x(), " x ", span.y(), " x ", span.z(),
      "; a mesh that is not flat but tiny needs rescaling)"));
}

}  // namespace

absl::StatusOr<SoupMesh> MeshFromPolygonSoup(const PolygonSoup& soup,
                                             const SoupMeshOptions& options) {
  int64_t triangles = 0;
  for (int64_t i = 0; i < soup.num_polygons(); ++i) {
    const int64_t n = soup.polygon_starts[i + 1] - soup.polygon_starts[i];
    if (n >= 3) triangles += n - 2;
  }
  if (triangles == 0) {
    return absl::InvalidArgumentError(
        "the file has no triangles; it must contain faces (polygons of at least three "
        "vertices), not only points or lines. If it is not in the format given, give the right "
        "one or none");
  }
  if (triangles > options.max_faces) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the mesh has ", triangles, " triangles, more than the limit of ",
                     options.max_faces, "; simplify it before uploading"));
  }
  RETURN_IF_ERROR(CheckCoordinates(soup));

  SoupMesh out;
  TriangleMesh& mesh = out.mesh;
  out.input_vertices = static_cast<int64_t>(soup.vertices.size());
  std::vector<int32_t> joined(soup.vertices.size());
  std::unordered_map<std::array<uint64_t, 3>, int32_t, PositionHash> ids;
  ids.reserve(soup.vertices.size());
  for (size_t v = 0; v < soup.vertices.size(); ++v) {
    const auto [it, inserted] =
        ids.try_emplace(PositionKey(soup.vertices[v]), static_cast<int32_t>(mesh.vertices.size()));
    if (inserted) mesh.vertices.push_back(soup.vertices[v]);
    joined[v] = it->second;
  }
  out.joined_vertices = out.input_vertices - mesh.num_vertices();

  mesh.faces.reserve(static_cast<size_t>(triangles));
  for (int64_t i = 0; i < soup.num_polygons(); ++i) {
    const absl::Span<const int32_t> polygon = soup.polygon(i);
    for (size_t k = 1; k + 1 < polygon.size(); ++k) {
      mesh.faces.push_back({joined[polygon[0]], joined[polygon[k]], joined[polygon[k + 1]]});
    }
  }

  std::vector<char> used(mesh.vertices.size(), 0);
  for (const auto& f : mesh.faces) {
    for (int32_t v : f) used[v] = 1;
    if (Degenerate(mesh, f)) ++out.degenerate_faces;
  }
  for (char u : used) out.unused_vertices += u ? 0 : 1;
  if (out.degenerate_faces == mesh.num_faces()) return AllDegenerateError(mesh, used);
  return out;
}

}  // namespace graspd
