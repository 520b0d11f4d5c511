// Garland-Heckbert simplification with CGAL 5.5's Surface_mesh_simplification.
//
// Policy choice: GarlandHeckbert_plane_policies, the classic plane quadrics of Garland &
// Heckbert 1997 (the paper's [35]): each vertex accumulates the squared distances to the planes
// of its incident faces, boundary edges get a perpendicular penalty plane (discontinuity
// multiplier 100, so open meshes such as the bunny keep their holes' outlines), and the
// collapsed vertex goes to the quadric's minimiser (falling back to the best point on the edge
// when the quadric is singular). The triangle / probabilistic variants regularise flat regions
// differently; they are not what the paper used and buy nothing measurable here.
//
// CGAL 5.5 has no face-count stop predicate, so a small one reads the live face count of the
// Surface_mesh (O(1): faces minus removed faces) before every collapse. Collapses that would
// flip a surrounding triangle's normal (Bounded_normal_change_filter) or leave a vertex of
// valence above 20 (see ValenceAndNormalFilter) are refused, and CGAL
// itself refuses collapses that break the link condition, so the output stays a valid
// oriented 2-manifold; when no collapse is left the simplifier stops above the target.
//
// Speed: CGAL's collapse loop costs ~10-15 us per collapse here (most of it re-evaluating the
// neighbouring edges' profiles and costs), so the first coarsening step of a large mesh
// dominates a hierarchy build. Large clean inputs are therefore split at the median plane of
// their longest axis into two halves that are simplified on two threads, with the edges along
// the cut constrained (never collapsed, their vertices never moved); the halves are stitched
// back along the untouched cut and a final pass over the whole mesh removes the cut's extra
// resolution, finishing at the target. The result is deterministic (it does not depend on
// thread timing) and is again a plain Garland-Heckbert simplification, only with the collapse
// order decided per half. Inputs that are not clean oriented manifolds take the serial path.

// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen, reached through CGAL's dynamic
// property maps of 4x4 quadrics (a default-constructed property value is copied). The warning
// is emitted after inlining, so it can only be silenced for the whole translation unit.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "core/cgal/quadric_simplification.h"

#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Bounded_normal_change_filter.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Constrained_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/simplification_input.h"

namespace graspd {
namespace {

namespace SMS = CGAL::Surface_mesh_simplification;
namespace PMP = CGAL::Polygon_mesh_processing;

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using VertexIndex = SurfaceMesh::Vertex_index;
using FaceIndex = SurfaceMesh::Face_index;
using EdgeIndex = SurfaceMesh::Edge_index;
using Policies = SMS::GarlandHeckbert_plane_policies<SurfaceMesh, Kernel>;

// Inputs with at least this many faces (and a reduction to at most kParallelMaxRatio of them)
// are simplified in two halves on two threads.
constexpr size_t kParallelMinFaces = 20000;
constexpr double kParallelMaxRatio = 0.8;

// Stops once the mesh has at most `target` faces (an interior collapse removes two faces, a
// boundary collapse one, so the result lands on target or target - 1).
class FaceCountStop {
 public:
  explicit FaceCountStop(size_t target) : target_(target) {}

  template <typename F, typename Profile>
  bool operator()(const F& /*current_cost*/, const Profile& profile,
                  std::size_t /*initial_edge_count*/, std::size_t /*current_edge_count*/) const {
    return profile.surface_mesh().number_of_faces() <= target_;
  }

 private:
  size_t target_;
};

Vec3 ToVec3(const Point& p) { return Vec3(p.x(), p.y(), p.z()); }

// Signed volume of the surface against the origin (times 6). Its sign says whether the faces
// point outward for a closed mesh, and is a usable proxy for a nearly closed one.
double SignedVolume6(const std::vector<Vec3>& v, const std::vector<std::array<int32_t, 3>>& f) {
  double vol = 0.0;
  for (const auto& t : f) vol += v[t[0]].dot(v[t[1]].cross(v[t[2]]));
  return vol;
}

// The fast path: the kept faces added as they are. Fails (false) if they are not an oriented
// 2-manifold with a consistent orientation (add_face refuses an edge used twice in one
// direction or a face that cannot be linked into a vertex's fan), or, with
// `allow_pinched_vertices` false, if some vertex joins two separate fans. `source_vertex`
// (optional) receives the input index of every mesh vertex (copies of a split pinched vertex
// included).
bool BuildDirectly(const TriangleMesh& mesh, const std::vector<char>& keep,
                   bool allow_pinched_vertices, SurfaceMesh* sm,
                   std::vector<int32_t>* source_vertex = nullptr) {
  sm->clear();
  size_t num_kept = 0;
  std::vector<char> used(mesh.vertices.size(), 0);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    if (!keep[f]) continue;
    ++num_kept;
    for (int32_t v : mesh.faces[f]) used[v] = 1;
  }
  sm->reserve(mesh.vertices.size(), num_kept * 3 / 2 + 3, num_kept);
  std::vector<VertexIndex> vmap(mesh.vertices.size());
  if (source_vertex != nullptr) source_vertex->clear();
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!used[v]) continue;
    const Vec3& p = mesh.vertices[v];
    vmap[v] = sm->add_vertex(Point(p.x(), p.y(), p.z()));
    if (source_vertex != nullptr) source_vertex->push_back(static_cast<int32_t>(v));
  }
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    if (!keep[f]) continue;
    const auto& t = mesh.faces[f];
    if (sm->add_face(vmap[t[0]], vmap[t[1]], vmap[t[2]]) == SurfaceMesh::null_face()) {
      return false;
    }
  }
  // A vertex where two fans only touch is legal for add_face but not for edge collapse: it is
  // split into one vertex per fan (the copies keep the input index).
  std::vector<std::vector<VertexIndex>> pinched;
  PMP::duplicate_non_manifold_vertices(
      *sm, CGAL::parameters::output_iterator(std::back_inserter(pinched)));
  if (source_vertex != nullptr) {
    source_vertex->resize(sm->num_vertices(), -1);
    for (const auto& copies : pinched) {
      for (size_t i = 1; i < copies.size(); ++i) {
        (*source_vertex)[copies[i].idx()] = (*source_vertex)[copies[0].idx()];
      }
    }
  }
  return pinched.empty() || allow_pinched_vertices;
}

// The slow path for inputs that are not a clean oriented manifold: repair the soup (merge
// duplicate points and polygons, drop degenerate ones), orient it (duplicating vertices where
// needed to make it manifold) and build the mesh from it.
absl::Status BuildFromSoup(const TriangleMesh& mesh, const std::vector<char>& keep,
                           SurfaceMesh* sm) {
  sm->clear();
  std::vector<Point> points;
  points.reserve(mesh.vertices.size());
  for (const Vec3& p : mesh.vertices) points.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::array<std::size_t, 3>> polygons;
  polygons.reserve(mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    if (!keep[f]) continue;
    const auto& t = mesh.faces[f];
    polygons.push_back({static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                        static_cast<std::size_t>(t[2])});
  }
  PMP::repair_polygon_soup(points, polygons);
  PMP::orient_polygon_soup(points, polygons);
  if (polygons.empty()) return absl::FailedPreconditionError("no faces left after repair");
  if (!PMP::is_polygon_soup_a_polygon_mesh(polygons)) {
    return absl::FailedPreconditionError(
        "the mesh cannot be made a manifold polygon mesh for simplification");
  }
  PMP::polygon_soup_to_polygon_mesh(points, polygons, *sm);
  PMP::duplicate_non_manifold_vertices(*sm);
  return absl::OkStatus();
}

// Refuses collapses that would leave a vertex with more than kMaxValence neighbours, then
// applies Bounded_normal_change_filter. On exactly planar patches (e.g. midpoint-subdivided
// input) every plane-quadric cost is zero, and unbounded zero-cost collapses pile up fans of
// hundreds of faces around one vertex: each later collapse there re-evaluates all their edges
// (superlinear time), and the vertex-sharing neighbourhoods N^eta the search walks would blow
// up. Well-shaped simplified meshes stay far below the bound (valence ~6, rarely above 12).
constexpr size_t kMaxValence = 20;

class ValenceAndNormalFilter {
 public:
  template <typename Profile>
  boost::optional<typename Profile::Point> operator()(
      const Profile& profile, boost::optional<typename Profile::Point> placement) const {
    if (!placement || profile.link().size() > kMaxValence) return boost::none;
    return normal_filter_(profile, placement);
  }

 private:
  SMS::Bounded_normal_change_filter<> normal_filter_;
};

void CollapseToTarget(SurfaceMesh& sm, size_t target) {
  if (sm.number_of_faces() <= target) return;
  Policies policies(sm);
  SMS::edge_collapse(sm, FaceCountStop(target),
                     CGAL::parameters::get_cost(policies.get_cost())
                         .get_placement(policies.get_placement())
                         .filter(ValenceAndNormalFilter()));
}

// As CollapseToTarget, but edges with ecm[e] set are never collapsed and their vertices never
// move (Constrained_placement puts a collapse onto the constrained endpoint).
template <typename Ecm>
void CollapseToTargetConstrained(SurfaceMesh& sm, size_t target, const Ecm& ecm) {
  if (sm.number_of_faces() <= target) return;
  Policies policies(sm);
  const SMS::Constrained_placement<Policies::Get_placement, Ecm> placement(
      ecm, policies.get_placement());
  SMS::edge_collapse(sm, FaceCountStop(target),
                     CGAL::parameters::get_cost(policies.get_cost())
                         .get_placement(placement)
                         .edge_is_constrained_map(ecm)
                         .filter(ValenceAndNormalFilter()));
}

// The live faces of `sm` as a compact mesh (vertices numbered in order of first use); faces
// that became exactly degenerate are dropped.
absl::StatusOr<TriangleMesh> ExtractMesh(const SurfaceMesh& sm) {
  TriangleMesh out;
  std::vector<int32_t> vmap(sm.num_vertices(), -1);
  out.faces.reserve(sm.number_of_faces());
  out.vertices.reserve(sm.number_of_vertices());
  for (FaceIndex f : sm.faces()) {
    std::array<VertexIndex, 3> vs;
    int k = 0;
    for (VertexIndex v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (k < 3) vs[k] = v;
      ++k;
    }
    if (k != 3) continue;
    const Vec3 pa = ToVec3(sm.point(vs[0])), pb = ToVec3(sm.point(vs[1])),
               pc = ToVec3(sm.point(vs[2]));
    if (!pa.allFinite() || !pb.allFinite() || !pc.allFinite()) {
      return absl::InternalError("simplification produced a non-finite vertex");
    }
    if (ExactlyDegenerate(pa, pb, pc)) continue;
    std::array<int32_t, 3> tri;
    for (int i = 0; i < 3; ++i) {
      int32_t& m = vmap[static_cast<size_t>(vs[i].idx())];
      if (m < 0) {
        m = static_cast<int32_t>(out.vertices.size());
        out.vertices.push_back(ToVec3(sm.point(vs[i])));
      }
      tri[i] = m;
    }
    out.faces.push_back(tri);
  }
  if (out.faces.empty()) return absl::InternalError("simplification left no faces");
  return out;
}

// One half of a split simplification.
struct Half {
  SurfaceMesh sm;
  std::vector<int32_t> source_vertex;  // input index of each sm vertex (before collapses)
  size_t target = 0;
};

// The two-thread path (see the file comment). Returns the stitched mesh before the final
// pass, or nullopt when the input does not split cleanly (the caller then goes serial).
std::optional<TriangleMesh> SimplifyHalves(const TriangleMesh& mesh, const std::vector<char>& keep,
                                           size_t num_kept, size_t target, int64_t* cut_count) {
  // Median plane of the longest axis of the kept faces' centroids.
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  std::vector<double> key(mesh.faces.size(), 0.0);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    if (!keep[f]) continue;
    const auto& t = mesh.faces[f];
    const Vec3 c = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0;
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  std::vector<std::pair<double, int32_t>> order;
  order.reserve(num_kept);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    if (!keep[f]) continue;
    const auto& t = mesh.faces[f];
    order.emplace_back(
        mesh.vertices[t[0]][axis] + mesh.vertices[t[1]][axis] + mesh.vertices[t[2]][axis],
        static_cast<int32_t>(f));
  }
  const size_t mid = order.size() / 2;
  std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(mid), order.end());
  std::vector<char> keep_side[2] = {std::vector<char>(mesh.faces.size(), 0),
                                    std::vector<char>(mesh.faces.size(), 0)};
  std::vector<unsigned char> vertex_sides(mesh.vertices.size(), 0);
  for (size_t i = 0; i < order.size(); ++i) {
    const int side = i < mid ? 0 : 1;
    const int32_t f = order[i].second;
    keep_side[side][f] = 1;
    for (int32_t v : mesh.faces[f]) vertex_sides[v] |= static_cast<unsigned char>(1 << side);
  }

  Half halves[2];
  size_t cut_edges = 0;
  for (int side = 0; side < 2; ++side) {
    Half& h = halves[side];
    if (!BuildDirectly(mesh, keep_side[side], /*allow_pinched_vertices=*/true, &h.sm,
                       &h.source_vertex)) {
      return std::nullopt;
    }
    // Cut edges: border edges of the half whose ends both lie on both sides.
    auto ecm = h.sm.add_property_map<EdgeIndex, bool>("e:graspd_cut", false).first;
    for (EdgeIndex e : h.sm.edges()) {
      if (!h.sm.is_border(e)) continue;
      const auto he = h.sm.halfedge(e);
      const int32_t a = h.source_vertex[h.sm.source(he).idx()];
      const int32_t b = h.source_vertex[h.sm.target(he).idx()];
      if (vertex_sides[a] == 3 && vertex_sides[b] == 3) {
        ecm[e] = true;
        if (side == 0) ++cut_edges;
      }
    }
  }
  *cut_count = static_cast<int64_t>(cut_edges);
  // The halves stop about two faces per cut edge above the target, for the final pass to
  // remove: the cut keeps the input's resolution, and its short edges are the cheapest.
  const double share0 =
      static_cast<double>(halves[0].sm.number_of_faces()) / static_cast<double>(num_kept);
  const double inner = static_cast<double>(target) + 2.0 * static_cast<double>(cut_edges);
  halves[0].target = std::max<size_t>(4, static_cast<size_t>(std::llround(inner * share0)));
  halves[1].target = std::max<size_t>(4, static_cast<size_t>(std::llround(inner * (1.0 - share0))));

  auto run = [](Half& h) {
    auto ecm = h.sm.property_map<EdgeIndex, bool>("e:graspd_cut").first;
    CollapseToTargetConstrained(h.sm, h.target, ecm);
  };
  {
    std::jthread second([&] { run(halves[1]); });
    run(halves[0]);
  }

  // Stitch: a vertex of either half that sits exactly where a vertex on both sides of the cut
  // was is that vertex (constrained cut vertices never move, but a collapse onto one may keep
  // the other endpoint's index, so positions and not indices identify them); every other
  // vertex is its half's own.
  struct PositionHash {
    size_t operator()(const std::array<double, 3>& p) const {
      size_t h = 0;
      for (double c : p) h = h * 1000003u ^ std::hash<double>()(c);
      return h;
    }
  };
  std::unordered_map<std::array<double, 3>, int32_t, PositionHash> cut_vertex_at;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (vertex_sides[v] != 3) continue;
    const Vec3& p = mesh.vertices[v];
    cut_vertex_at.emplace(std::array<double, 3>{p.x(), p.y(), p.z()}, static_cast<int32_t>(v));
  }
  TriangleMesh out;
  std::vector<int32_t> shared(mesh.vertices.size(), -1);
  for (int side = 0; side < 2; ++side) {
    const Half& h = halves[side];
    std::vector<int32_t> local(h.sm.num_vertices(), -1);
    for (FaceIndex f : h.sm.faces()) {
      std::array<int32_t, 3> tri;
      int k = 0;
      for (VertexIndex v : CGAL::vertices_around_face(h.sm.halfedge(f), h.sm)) {
        if (k >= 3) break;
        int32_t& id = local[v.idx()];
        if (id < 0) {
          const Vec3 p = ToVec3(h.sm.point(v));
          const auto it = cut_vertex_at.find({p.x(), p.y(), p.z()});
          if (it != cut_vertex_at.end() && shared[it->second] >= 0) {
            id = shared[it->second];
          } else {
            id = static_cast<int32_t>(out.vertices.size());
            out.vertices.push_back(p);
            if (it != cut_vertex_at.end()) shared[it->second] = id;
          }
        }
        tri[k++] = id;
      }
      if (k == 3) out.faces.push_back(tri);
    }
  }
  return out;
}

// The whole job for a mesh whose faces `keep` marks.
absl::StatusOr<TriangleMesh> Simplify(const TriangleMesh& mesh, const std::vector<char>& keep,
                                      int64_t target_faces, bool allow_split,
                                      QuadricSimplificationStats* stats) {
  const size_t num_kept = static_cast<size_t>(std::count(keep.begin(), keep.end(), 1));
  const size_t target = static_cast<size_t>(target_faces);
  if (allow_split && num_kept >= kParallelMinFaces &&
      static_cast<double>(target) <= kParallelMaxRatio * static_cast<double>(num_kept)) {
    int64_t cut_edges = 0;
    std::optional<TriangleMesh> stitched = SimplifyHalves(mesh, keep, num_kept, target, &cut_edges);
    if (stitched.has_value()) {
      stats->split = true;
      stats->cut_edges = cut_edges;
      stats->stitched_faces = stitched->num_faces();
      std::vector<char> nondegenerate(stitched->faces.size(), 1);
      for (size_t f = 0; f < stitched->faces.size(); ++f) {
        const auto& t = stitched->faces[f];
        nondegenerate[f] = !ExactlyDegenerate(stitched->vertices[t[0]], stitched->vertices[t[1]],
                                              stitched->vertices[t[2]]);
      }
      absl::StatusOr<TriangleMesh> out =
          Simplify(*stitched, nondegenerate, target_faces, /*allow_split=*/false, stats);
      if (out.ok()) return out;
    }
  }

  SurfaceMesh sm;
  bool repaired = false;
  if (!BuildDirectly(mesh, keep, /*allow_pinched_vertices=*/true, &sm)) {
    repaired = true;
    stats->repaired = true;
    const absl::Status st = BuildFromSoup(mesh, keep, &sm);
    if (!st.ok()) return st;
  }
  if (sm.number_of_faces() == 0) {
    return absl::FailedPreconditionError("the mesh has no non-degenerate faces");
  }
  CollapseToTarget(sm, target);
  absl::StatusOr<TriangleMesh> out = ExtractMesh(sm);
  if (!out.ok()) return out;

  // orient_polygon_soup may have chosen the other orientation for a repaired mesh: restore the
  // input's sense (CCW seen from outside) by the sign of the enclosed volume.
  if (repaired) {
    std::vector<std::array<int32_t, 3>> kept_faces;
    kept_faces.reserve(num_kept);
    for (size_t f = 0; f < mesh.faces.size(); ++f) {
      if (keep[f]) kept_faces.push_back(mesh.faces[f]);
    }
    const double before = SignedVolume6(mesh.vertices, kept_faces);
    const double after = SignedVolume6(out->vertices, out->faces);
    if ((before > 0) != (after > 0) && before != 0.0 && after != 0.0) {
      for (auto& t : out->faces) std::swap(t[1], t[2]);
    }
  }
  return out;
}

absl::StatusOr<TriangleMesh> SimplifyUnguarded(const TriangleMesh& mesh, int64_t target_faces,
                                               const QuadricSimplificationOptions& options,
                                               QuadricSimplificationStats* stats) {
  if (target_faces < 4) {
    return absl::InvalidArgumentError(
        absl::StrCat("target_faces must be at least 4, got ", target_faces));
  }
  absl::StatusOr<std::vector<char>> keep = NondegenerateFaceMask(mesh);
  if (!keep.ok()) return keep.status();
  return Simplify(mesh, *keep, target_faces, options.allow_parallel_split, stats);
}

}  // namespace

absl::StatusOr<TriangleMesh> SimplifyByQuadrics(const TriangleMesh& mesh, int64_t target_faces) {
  return SimplifyByQuadrics(mesh, target_faces, QuadricSimplificationOptions{});
}

absl::StatusOr<TriangleMesh> SimplifyByQuadrics(const TriangleMesh& mesh, int64_t target_faces,
                                                const QuadricSimplificationOptions& options,
                                                QuadricSimplificationStats* stats) {
  QuadricSimplificationStats local;
  if (stats == nullptr) stats = &local;
  *stats = QuadricSimplificationStats{};
  // CGAL reports violated preconditions (and allocation failures) by exceptions.
  try {
    return SimplifyUnguarded(mesh, target_faces, options, stats);
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("quadric simplification failed: ", e.what()));
  }
}

}  // namespace graspd
