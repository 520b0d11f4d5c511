// Orientation repair with CGAL (the only translation unit of core/mesh's pipeline that sees
// CGAL, so its slow compile stays in one place).
//
// 1. Faces with a repeated vertex index have no orientation and are left alone.
// 2. If some edge shared by exactly two faces is traversed twice in the same direction, the
//    soup is handed (as a copy) to CGAL::Polygon_mesh_processing::orient_polygon_soup. Its
//    visitor reports which polygons it reversed; only that is applied to our faces, so face and
//    vertex indices never change (the points CGAL duplicates live only in the copy). CGAL keeps
//    the orientation of the first polygon of each component; per edge-connected component we
//    then keep whichever orientation the majority of the input faces had.
// 3. If an edge is still traversed twice in the same direction, the surface is not orientable
//    (a Moebius strip, a Klein bottle): InvalidArgument.
// 4. Volume: a closed surface is handed to PMP::orient_to_bound_a_volume (on a Surface_mesh
//    with the same face order), which orients every closed component to bound a positive volume
//    (nested shells alternate). An open surface bounds no volume, and its signed volume V(q)
//    about a point q depends on q: V(q) = V(c) - (q - c).A / 3, A the sum of the face area
//    vectors (0 for a closed surface). It is flipped as a whole only if the sign is clear: V < 0
//    about the centroid c of its vertices for every q within the bounding sphere, i.e.
//    -V(c) > s |A| / 3 + 1e-9 s^3 (s the largest distance of a vertex from c). A scan with small
//    holes (the bunny) inside out is flipped; a patch, a single face or a folded sheet is left
//    as it is.
#include "core/cgal/orientation.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstddef>
#include <numeric>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/sort_by_bounded_key.h"

namespace graspd {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;

// orient_polygon_soup copies its visitor, so it reports through a pointer.
struct ReversalRecorder : PMP::Default_orientation_visitor {
  std::vector<char>* reversed = nullptr;
  void polygon_orientation_reversed(std::size_t polygon) { (*reversed)[polygon] ^= 1; }
};

bool Orientable(const std::array<int32_t, 3>& f) {
  return f[0] != f[1] && f[1] != f[2] && f[0] != f[2];
}

void Reverse(std::array<int32_t, 3>& f) { std::swap(f[1], f[2]); }

// One traversal of an undirected edge (lo < hi) by a face.
struct EdgeUse {
  int32_t lo;
  int32_t hi;
  int32_t face;
  bool forward;  // the face goes lo -> hi
};

std::vector<EdgeUse> SortedEdgeUses(const TriangleMesh& mesh, const std::vector<int32_t>& faces) {
  return SortedByBoundedKey<EdgeUse>(
      static_cast<int32_t>(mesh.vertices.size()),
      [&](auto emit) {
        for (int32_t fi : faces) {
          const auto& f = mesh.faces[fi];
          for (int k = 0; k < 3; ++k) {
            const int32_t a = f[k];
            const int32_t b = f[(k + 1) % 3];
            emit(a < b ? EdgeUse{a, b, fi, true} : EdgeUse{b, a, fi, false});
          }
        }
      },
      [](const EdgeUse& u) { return u.lo; },
      [](const EdgeUse& x, const EdgeUse& y) {
        return x.hi != y.hi ? x.hi < y.hi : x.face < y.face;
      });
}

struct EdgeSummary {
  int64_t same_direction = 0;      // two-face edges traversed twice in one direction
  bool closed = true;              // every edge has exactly two faces
  int64_t boundary_edges = 0;      // used by one face
  int64_t non_manifold_edges = 0;  // used by more than two
  std::vector<std::pair<int32_t, int32_t>> manifold_pairs;  // faces sharing a two-face edge
};

EdgeSummary Summarize(const TriangleMesh& mesh, const std::vector<int32_t>& faces) {
  const std::vector<EdgeUse> uses = SortedEdgeUses(mesh, faces);
  EdgeSummary s;
  for (size_t i = 0; i < uses.size();) {
    size_t j = i + 1;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    if (j - i == 2) {
      if (uses[i].forward == uses[i + 1].forward) ++s.same_direction;
      s.manifold_pairs.emplace_back(uses[i].face, uses[i + 1].face);
    } else {
      s.closed = false;
      if (j - i == 1) ++s.boundary_edges;
      if (j - i > 2) ++s.non_manifold_edges;
    }
    i = j;
  }
  return s;
}

int32_t Find(std::vector<int32_t>& parent, int32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

// Signed volume of the faces about c (six times the volume, sign is what matters).
double SignedVolumeAbout(const TriangleMesh& mesh, const std::vector<int32_t>& faces,
                         const Vec3& c) {
  double v = 0;
  for (int32_t fi : faces) {
    const auto& f = mesh.faces[fi];
    const Vec3 a = mesh.vertices[f[0]] - c;
    const Vec3 b = mesh.vertices[f[1]] - c;
    const Vec3 d = mesh.vertices[f[2]] - c;
    v += a.dot(b.cross(d));
  }
  return v / 6.0;
}

// Returns true if it decided (closed, all faces accepted by Surface_mesh), applying the flips.
bool OrientClosedWithCgal(TriangleMesh& mesh, const std::vector<int32_t>& faces) {
  SurfaceMesh sm;
  sm.reserve(mesh.vertices.size(), faces.size() * 3 / 2, faces.size());
  // Only the vertices of `faces`: an isolated vertex (one no face uses, which a mesh may have)
  // makes orient_to_bound_a_volume dereference its null halfedge (SEGV; issue 6, found by
  // tests/fuzz/mesh_upload_fuzzer).
  std::vector<SurfaceMesh::Vertex_index> vh(mesh.vertices.size(), SurfaceMesh::null_vertex());
  std::vector<int32_t> mesh_vertex;  // of each Surface_mesh vertex
  const auto vertex = [&](int32_t v) {
    if (vh[v] == SurfaceMesh::null_vertex()) {
      const Vec3& p = mesh.vertices[v];
      vh[v] = sm.add_vertex(Point(p.x(), p.y(), p.z()));
      mesh_vertex.push_back(v);
    }
    return vh[v];
  };
  std::vector<SurfaceMesh::Face_index> fh;
  fh.reserve(faces.size());
  for (int32_t fi : faces) {
    const auto& f = mesh.faces[fi];
    const SurfaceMesh::Face_index h = sm.add_face(vertex(f[0]), vertex(f[1]), vertex(f[2]));
    if (h == SurfaceMesh::null_face()) return false;  // non-manifold vertex: let the caller decide
    fh.push_back(h);
  }
  if (!CGAL::is_closed(sm)) return false;
  PMP::orient_to_bound_a_volume(sm);
  for (size_t i = 0; i < faces.size(); ++i) {
    auto& f = mesh.faces[faces[i]];
    const SurfaceMesh::Halfedge_index h = sm.halfedge(fh[i]);
    // Read the face's cycle back; it starts anywhere, so find f[0] and look at its successor.
    std::array<int32_t, 3> cycle;
    SurfaceMesh::Halfedge_index g = h;
    for (int k = 0; k < 3; ++k) {
      cycle[k] = mesh_vertex[sm.target(g).idx()];
      g = sm.next(g);
    }
    for (int k = 0; k < 3; ++k) {
      if (cycle[k] == f[0]) {
        if (cycle[(k + 1) % 3] != f[1]) Reverse(f);
        break;
      }
    }
  }
  return true;
}

}  // namespace

absl::Status OrientConsistently(TriangleMesh& mesh, OrientationRepair* repair) {
  const int64_t nv = mesh.num_vertices();
  std::vector<int32_t> faces;  // the faces that have an orientation
  faces.reserve(mesh.faces.size());
  for (int32_t i = 0; i < mesh.num_faces(); ++i) {
    const auto& f = mesh.faces[i];
    for (int32_t v : f) {
      if (v < 0 || v >= nv) {
        return absl::InvalidArgumentError(absl::StrCat("face ", i, " refers to vertex ", v,
                                                       ", but the mesh has ", nv, " vertices"));
      }
    }
    if (Orientable(f)) faces.push_back(i);
  }
  OrientationRepair result;
  if (faces.empty()) {
    if (repair != nullptr) *repair = result;
    return absl::OkStatus();
  }
  const std::vector<std::array<int32_t, 3>> input = mesh.faces;

  EdgeSummary summary = Summarize(mesh, faces);
  // Reversing faces changes no undirected edge: these counts hold for the result too.
  result.boundary_edges = summary.boundary_edges;
  result.non_manifold_edges = summary.non_manifold_edges;
  if (summary.same_direction > 0) {
    std::vector<Point> points;
    points.reserve(mesh.vertices.size());
    for (const Vec3& p : mesh.vertices) points.emplace_back(p.x(), p.y(), p.z());
    std::vector<std::array<std::size_t, 3>> polygons;
    polygons.reserve(faces.size());
    for (int32_t fi : faces) {
      const auto& f = mesh.faces[fi];
      polygons.push_back({static_cast<std::size_t>(f[0]), static_cast<std::size_t>(f[1]),
                          static_cast<std::size_t>(f[2])});
    }
    std::vector<char> reversed(polygons.size(), 0);
    ReversalRecorder recorder;
    recorder.reversed = &reversed;
    PMP::orient_polygon_soup(points, polygons, CGAL::parameters::visitor(recorder));
    for (size_t i = 0; i < faces.size(); ++i) {
      if (reversed[i]) Reverse(mesh.faces[faces[i]]);
    }
    summary = Summarize(mesh, faces);
    if (summary.same_direction > 0) {
      mesh.faces = input;
      return absl::InvalidArgumentError(absl::StrCat(
          "the faces cannot be oriented consistently: the surface is not orientable (like a "
          "Moebius strip); even after re-orientation ",
          summary.same_direction,
          " edge(s) are traversed twice in the same direction by their two faces. Export a "
          "closed, orientable surface (or cut it into orientable pieces)"));
    }
    // Keep the majority's orientation in each edge-connected component.
    std::vector<int32_t> parent(mesh.faces.size());
    std::iota(parent.begin(), parent.end(), 0);
    for (const auto& [a, b] : summary.manifold_pairs) parent[Find(parent, a)] = Find(parent, b);
    std::vector<int64_t> size(mesh.faces.size(), 0), changed(mesh.faces.size(), 0);
    for (size_t i = 0; i < faces.size(); ++i) {
      const int32_t root = Find(parent, faces[i]);
      ++size[root];
      if (reversed[i]) ++changed[root];
    }
    for (size_t i = 0; i < faces.size(); ++i) {
      const int32_t root = Find(parent, faces[i]);
      if (2 * changed[root] > size[root]) Reverse(mesh.faces[faces[i]]);
    }
  }

  bool decided = false;
  if (summary.closed) decided = OrientClosedWithCgal(mesh, faces);
  if (!decided) {
    std::vector<char> used(mesh.vertices.size(), 0);
    for (int32_t fi : faces) {
      for (int32_t v : mesh.faces[fi]) used[v] = 1;
    }
    Vec3 c = Vec3::Zero();
    int64_t n = 0;
    for (size_t v = 0; v < used.size(); ++v) {
      if (used[v]) {
        c += mesh.vertices[v];
        ++n;
      }
    }
    c /= static_cast<double>(n);
    double s = 0;
    for (size_t v = 0; v < used.size(); ++v) {
      if (used[v]) s = std::max(s, (mesh.vertices[v] - c).norm());
    }
    Vec3 area = Vec3::Zero();
    for (int32_t fi : faces) {
      const auto& f = mesh.faces[fi];
      area += 0.5 * (mesh.vertices[f[1]] - mesh.vertices[f[0]])
                        .cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
    }
    if (-SignedVolumeAbout(mesh, faces, c) > s * area.norm() / 3.0 + 1e-9 * s * s * s) {
      for (int32_t fi : faces) Reverse(mesh.faces[fi]);
    }
  }

  int64_t net = 0;
  for (int32_t fi : faces) {
    if (mesh.faces[fi] != input[fi]) ++net;
  }
  const int64_t total = static_cast<int64_t>(faces.size());
  if (2 * net > total) {
    result.flipped_inside_out = true;
    result.reoriented_faces = total - net;
  } else {
    result.reoriented_faces = net;
  }
  if (repair != nullptr) *repair = result;
  return absl::OkStatus();
}

}  // namespace graspd
