// meshoptimizer 0.18's simplifier (Debian's libmeshoptimizer-dev): plane quadrics per vertex
// (area-weighted, with perpendicular planes along open borders), edges collapsed in passes of
// the cheapest independent collapses, each onto the endpoint of least error; collapses that
// flip a triangle are refused, and vertices where the surface is not a disc or a half-disc are
// never moved. It is about 4x cheaper per collapse than CGAL's Surface_mesh_simplification,
// whose bookkeeping (half-edge mesh, per-edge profiles re-evaluated after every collapse)
// dominates a hierarchy build.
//
// meshoptimizer reads float positions. The hierarchy simplifies meshes in level 0's
// normalised frame (unit ball about the origin), where float keeps ~7 significant digits of
// every coordinate whatever the input's placement or scale; the output vertices are the input
// doubles themselves, never the float copies.
//
// meshoptimizer does not check the link condition, so a collapse can (rarely) fold two faces
// onto the same three vertices or pinch an edge between three faces. Such faces are found
// after the run: a pair of faces on the same vertices is dropped (a zero-volume fold), and
// anything else that is not an oriented 2-manifold edge makes the call fail, for the caller
// to fall back to the CGAL simplifier.
#include "bench/meshopt_simplification.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cstddef>
#include <unordered_map>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/cgal/quadric_simplification.h"
#include "core/common/simplification_input.h"

namespace graspd::bench {
namespace {

uint64_t EdgeKey(uint32_t a, uint32_t b) { return (static_cast<uint64_t>(a) << 32) | b; }

// Drops faces on the same three vertices as another face (all copies when two of them have
// opposite orientations, all but the first otherwise). Returns false if the rest still has a
// directed edge used twice or an edge shared by more than two faces.
bool MakeEdgeManifold(std::vector<std::array<uint32_t, 3>>* faces, int64_t* dropped) {
  std::vector<char> keep(faces->size(), 1);
  {
    // Faces keyed by their sorted vertex triple: same key, same vertices.
    struct Key {
      std::array<uint32_t, 3> v;
      bool operator==(const Key& o) const { return v == o.v; }
    };
    struct KeyHash {
      size_t operator()(const Key& k) const {
        return std::hash<uint64_t>()(EdgeKey(k.v[0], k.v[1]) * 0x9E3779B97F4A7C15ull ^ k.v[2]);
      }
    };
    std::unordered_map<Key, size_t, KeyHash> first;
    first.reserve(faces->size());
    for (size_t f = 0; f < faces->size(); ++f) {
      Key k{(*faces)[f]};
      std::sort(k.v.begin(), k.v.end());
      auto [it, inserted] = first.emplace(k, f);
      if (inserted) continue;
      keep[f] = 0;
      // Opposite orientation: an even permutation of one is an odd one of the other.
      const auto& a = (*faces)[it->second];
      const auto& b = (*faces)[f];
      const bool same_sense = (a[0] == b[0] && a[1] == b[1]) || (a[0] == b[1] && a[1] == b[2]) ||
                              (a[0] == b[2] && a[1] == b[0]);
      if (!same_sense) keep[it->second] = 0;
    }
  }
  std::vector<std::array<uint32_t, 3>> kept;
  kept.reserve(faces->size());
  for (size_t f = 0; f < faces->size(); ++f) {
    if (keep[f]) {
      kept.push_back((*faces)[f]);
    } else {
      ++*dropped;
    }
  }
  *faces = std::move(kept);
  // Every directed edge at most once, every undirected edge in at most two faces.
  std::vector<uint64_t> directed;
  directed.reserve(faces->size() * 3);
  for (const auto& t : *faces) {
    for (int i = 0; i < 3; ++i) directed.push_back(EdgeKey(t[i], t[(i + 1) % 3]));
  }
  std::sort(directed.begin(), directed.end());
  return std::adjacent_find(directed.begin(), directed.end()) == directed.end();
  // (With every directed edge unique, an undirected edge has at most two faces.)
}

}  // namespace

absl::StatusOr<TriangleMesh> SimplifyOntoInputVertices(const TriangleMesh& mesh,
                                                       int64_t target_faces,
                                                       MeshoptSimplificationStats* stats) {
  MeshoptSimplificationStats local;
  if (stats == nullptr) stats = &local;
  *stats = MeshoptSimplificationStats{};
  if (target_faces < 4) {
    return absl::InvalidArgumentError(
        absl::StrCat("target_faces must be at least 4, got ", target_faces));
  }
  const int64_t nv = mesh.num_vertices();
  absl::StatusOr<std::vector<char>> keep = NondegenerateFaceMask(mesh);
  if (!keep.ok()) return keep.status();
  std::vector<unsigned int> indices;
  indices.reserve(mesh.faces.size() * 3);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    if (!(*keep)[f]) continue;
    for (int32_t v : mesh.faces[f]) indices.push_back(static_cast<unsigned int>(v));
  }
  if (indices.empty()) return absl::FailedPreconditionError("the mesh has no usable faces");
  std::vector<float> positions(static_cast<size_t>(nv) * 3);
  for (int64_t v = 0; v < nv; ++v) {
    for (int k = 0; k < 3; ++k) {
      positions[static_cast<size_t>(3 * v + k)] = static_cast<float>(mesh.vertices[v][k]);
    }
  }
  std::vector<unsigned int> out_indices(indices.size());
  const size_t target_indices =
      std::min(indices.size(), static_cast<size_t>(target_faces) * static_cast<size_t>(3));
  const size_t n = meshopt_simplify(out_indices.data(), indices.data(), indices.size(),
                                    positions.data(), static_cast<size_t>(nv), 3 * sizeof(float),
                                    target_indices, FLT_MAX, /*options=*/0, nullptr);

  std::vector<std::array<uint32_t, 3>> faces;
  faces.reserve(n / 3);
  for (size_t i = 0; i + 2 < n; i += 3) {
    const std::array<uint32_t, 3> t = {out_indices[i], out_indices[i + 1], out_indices[i + 2]};
    // Distinct indices may still be collinear points (in double): such a face has no normal.
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
        ExactlyDegenerate(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]])) {
      ++stats->dropped_faces;
      continue;
    }
    faces.push_back(t);
  }
  if (!MakeEdgeManifold(&faces, &stats->dropped_faces)) {
    return absl::FailedPreconditionError("the simplified mesh is not edge-manifold");
  }
  if (faces.empty()) return absl::FailedPreconditionError("simplification left no faces");

  TriangleMesh out;
  std::vector<int32_t> vmap(static_cast<size_t>(nv), -1);
  out.faces.reserve(faces.size());
  for (const auto& t : faces) {
    std::array<int32_t, 3> tri;
    for (int k = 0; k < 3; ++k) {
      int32_t& m = vmap[t[k]];
      if (m < 0) {
        m = static_cast<int32_t>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[t[k]]);
      }
      tri[k] = m;
    }
    out.faces.push_back(tri);
  }
  return out;
}

absl::StatusOr<TriangleMesh> SimplifyLevelWithMeshopt(const TriangleMesh& mesh,
                                                      int64_t target_faces) {
  absl::StatusOr<TriangleMesh> fast = SimplifyOntoInputVertices(mesh, target_faces);
  if (fast.ok()) {
    const double got = static_cast<double>(fast->num_faces());
    if (got <= 1.1 * static_cast<double>(target_faces) + 2) return fast;
    if (fast->num_faces() < mesh.num_faces()) return SimplifyByQuadrics(*fast, target_faces);
  }
  return SimplifyByQuadrics(mesh, target_faces);
}

}  // namespace graspd::bench
