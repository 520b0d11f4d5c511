// Garland & Heckbert 1997 (the paper's [35]) on flat arrays, in passes.
//
// The metric and rules are those of the CGAL path (core/cgal/quadric_simplification.cc):
// every vertex starts with the plane quadrics of its faces (unit normals, unweighted) plus,
// along open borders, a perpendicular plane weighted 100; a collapsed edge goes to its summed
// quadric's minimiser (the best point on the edge when the 3x3 system is singular or badly
// conditioned) and costs the quadric there. A collapse is refused if it breaks the link
// condition (the edge's endpoints share other neighbours than the edge's opposite vertices, or
// would fold a tetrahedron flat), joins two border vertices through the interior, flips a
// surrounding face's normal (a non-positive dot product of the old and new normals, as
// Bounded_normal_change_filter), or leaves a vertex of more than 20 neighbours. Vertices whose
// faces do not form one fan (or half-fan at a border) are never moved.
//
// Instead of one priority queue updated after every collapse (what dominates CGAL's time),
// the collapses are made in passes: each pass builds vertex -> face rows of the current mesh,
// costs every edge, orders the cheapest ones (half as many as collapses are still needed) by
// (cost, vertex pair) and collapses them in that order, skipping an edge whose endpoint an
// earlier collapse of the pass already moved or removed (its cost is stale) and checking every
// rule on the faces as they are at that moment. While it has collapsed fewer than a sixth of that
// many edges, the pass orders and tries the next as many: a set of edges that is every
// edge among its vertices (about three per vertex) can collapse at most a sixth of them, as each
// collapse locks two vertices, so fewer means the cheapest edges lie in clusters (subdivision's
// flat patches) or are ones no collapse is allowed on (late passes). Edges with no locked
// endpoint keep exact costs, so going deeper only departs further from the global cheapest-first
// order. On the four bundled meshes a pass's first chunk always collapses more than that (at
// least 18.7 % on fandisk, 34.6 % on bunny, spot and homer), so their levels are those of the
// former rule (a next chunk only below an eighth). On the 1.1M-face bunny (stanford-bunny x16) 33
// of the first coarsening's 52 passes collapsed 11.4-16.5 % of their first chunk (up to 80 % of the
// edges tried skipped on a locked endpoint); with the rule it takes 39 passes (all levels: 89
// instead of 102), for 5-7 % less build time (bench/README.md, "Hierarchy build"). The
// solver's median Q over 100 seeds on the levels that changed: bunny x16 0.0478 (before 0.0480),
// fandisk x4 0.0561 (0.0474), fandisk x16 0.0484 (0.0458), spot x16 0.0636 (0.0523), spot x64
// 0.0632 (0.0642), homer x16 0.0632 (0.0603); spot, bunny and homer x4 are unchanged.
// A pass rescans only the vertices whose faces the last one changed and recosts only the edges
// at a vertex it moved: the other edges, flags and costs are the same doubles as a full rescan
// would give (on the 1.1M-face bunny, before the rule above, 6.5M edge costs over 52 passes
// instead of 25.6M), so the result does not depend on it; nor on the
// second thread a pass over a large mesh splits those scans and costs with when the caller's
// second core is free (each half writes only its own vertices' data). Costing every edge, a
// pass over 100k faces or more lists for ordering only those up to a bound the last pass left (the
// candidate at twice the rank it ordered to), and the others only once a chunk reaches past them:
// what is ordered is the same as from the full list (Pass; on the 1.1M-face bunny 3.71 -> 3.33 s
// build wall). Once a third of the vertices are on no face, those are dropped between passes and
// the rest renumbered in their order, which keeps every comparison of indices (Renumber). Passes
// repeat until the target is met (target or target - 1 faces) or no edge can be collapsed. The
// order is a total order on doubles, so the result depends only on the input; and, as with CGAL's,
// a perturbation of the input in its last bits (a mesh placed 1e9 away from the origin, then
// normalised) leaves the choices unchanged (tests/core/mesh/placement_exactness_test.cc).
//
// Cost: a few microseconds per collapse, about a quarter of CGAL's CPU (bench/README.md,
// "Hierarchy build").
#include "core/hierarchy/edge_collapse.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <new>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/huge_page_vector.h"
#include "core/common/simplification_input.h"

namespace graspd {
namespace {

constexpr size_t kMaxValence = 20;
// A pass splits its vertex scans and edge costs in two halves, one on a second thread, when the
// mesh has this many faces (and the caller says the second core is free).
constexpr size_t kTwoThreadMinFaces = 100000;
// A pass orders the cheapest (faces in excess) / kChunkDivisor edges, i.e. half as many as
// collapses are still needed on a closed mesh. Larger chunks mean fewer passes but collapses
// further from the global cheapest-first order: on the bunny, median Q of 100 solver runs was
// 0.0367 with divisor 1, 0.0485 with 4 (CGAL's levels: 0.0447), for 20 % more time than 1.
constexpr size_t kChunkDivisor = 4;
// A pass goes on to the next chunk while it has collapsed fewer than chunk / kDenseChunk
// candidates. A chunk made of every edge among a set of vertices (about three per vertex) can
// collapse at most a sixth of them, as a collapse locks both endpoints: fewer than that means
// the cheapest edges are clustered, and the pass takes further ones instead of leaving the
// rest of its excess to another pass (file comment).
constexpr size_t kDenseChunk = 6;
// A pass lists only the candidates up to the one at kReach times the rank its predecessor
// ordered to (Pass): the others are listed only when a chunk needs them. Only for passes over
// at least kBoundMinFaces faces: on smaller meshes the candidates fit in the caches, and the
// extra selection for the bound and the second listings cost more than they save (bunny,
// 69k faces: first coarsening 70 -> 77 ms).
constexpr size_t kReach = 2;
constexpr size_t kBoundMinFaces = 100000;
// A pass prefetches the far data of its vertex scans and edge costs only over at least this
// many faces (below, they are mostly in the caches and the hints only cost: bunny, 69k faces,
// first coarsening 77 -> 83 ms with them).
constexpr size_t kPrefetchMinFaces = 100000;
// Between passes, the vertices no face uses any more are dropped once they are more than
// 1 - kRenumberNum / kRenumberDen of all (Renumber).
constexpr size_t kRenumberNum = 2, kRenumberDen = 3;
constexpr double kBorderWeight = 100.0;
// The 3x3 system is solved when |det A| > kSingular * (trace A / 3)^3.
constexpr double kSingular = 1e-10;

// The collapser's arrays of 2 MiB or more are on transparent huge pages: its checks read
// positions, rows and faces in cost order, scattered over the mesh, so with 4 KiB pages most of
// them also miss the TLB. UnzeroedArray: for arrays grown a row at a time and then written
// through a pointer.
template <typename T>
using Array = HugePageZeroedVector<T>;
template <typename T>
using UnzeroedArray = HugePageVector<T>;

// Symmetric 4x4 [A b; b^T c]: q(p) = p^T A p + 2 b.p + c.
struct Quadric {
  double xx = 0, xy = 0, xz = 0, xw = 0, yy = 0, yz = 0, yw = 0, zz = 0, zw = 0, ww = 0;

  void AddPlane(const Vec3& n, double d, double w) {
    xx += w * n.x() * n.x();
    xy += w * n.x() * n.y();
    xz += w * n.x() * n.z();
    xw += w * n.x() * d;
    yy += w * n.y() * n.y();
    yz += w * n.y() * n.z();
    yw += w * n.y() * d;
    zz += w * n.z() * n.z();
    zw += w * n.z() * d;
    ww += w * d * d;
  }
  Quadric operator+(const Quadric& o) const {
    Quadric q;
    q.xx = xx + o.xx;
    q.xy = xy + o.xy;
    q.xz = xz + o.xz;
    q.xw = xw + o.xw;
    q.yy = yy + o.yy;
    q.yz = yz + o.yz;
    q.yw = yw + o.yw;
    q.zz = zz + o.zz;
    q.zw = zw + o.zw;
    q.ww = ww + o.ww;
    return q;
  }
  double Eval(const Vec3& p) const {
    const double x = p.x(), y = p.y(), z = p.z();
    return xx * x * x + 2 * xy * x * y + 2 * xz * x * z + 2 * xw * x + yy * y * y + 2 * yz * y * z +
           2 * yw * y + zz * z * z + 2 * zw * z + ww;
  }
};

// The minimiser of q, or the best point of the segment [a, b] when q's 3x3 part is singular.
Vec3 Placement(const Quadric& q, const Vec3& a, const Vec3& b) {
  // Cofactors of the symmetric 3x3 part: A^-1 = C / det.
  const double c00 = q.yy * q.zz - q.yz * q.yz, c01 = q.xz * q.yz - q.xy * q.zz,
               c02 = q.xy * q.yz - q.xz * q.yy, c11 = q.xx * q.zz - q.xz * q.xz,
               c12 = q.xy * q.xz - q.xx * q.yz, c22 = q.xx * q.yy - q.xy * q.xy;
  const double det = q.xx * c00 + q.xy * c01 + q.xz * c02;
  const double t = (q.xx + q.yy + q.zz) / 3.0;
  if (std::abs(det) > kSingular * t * t * t) {
    const double inv = 1.0 / det;
    const Vec3 p(-(c00 * q.xw + c01 * q.yw + c02 * q.zw) * inv,
                 -(c01 * q.xw + c11 * q.yw + c12 * q.zw) * inv,
                 -(c02 * q.xw + c12 * q.yw + c22 * q.zw) * inv);
    if (p.allFinite()) return p;
  }
  // q(a + s d) = qa + s * lin + s^2 * quad along the segment.
  const Vec3 d = b - a;
  const double quad = q.Eval(b) - 2 * q.Eval(0.5 * (a + b)) + q.Eval(a);  // s^2 coefficient / 2
  const double fa = q.Eval(a), fb = q.Eval(b);
  if (quad > 0) {
    const double s = 0.5 - (fb - fa) / (4 * quad);  // vertex of the parabola through a, mid, b
    if (s > 0 && s < 1) return a + s * d;
  }
  if (fa == fb) return 0.5 * (a + b);
  return fa < fb ? a : b;
}

uint64_t Key(uint32_t a, uint32_t b) {
  return a < b ? (static_cast<uint64_t>(a) << 32) | b : (static_cast<uint64_t>(b) << 32) | a;
}

struct Candidate {
  double cost;
  uint64_t key;  // the vertex pair, smaller index high
  bool operator<(const Candidate& o) const {
    return cost < o.cost || (cost == o.cost && key < o.key);
  }
};

class Collapser {
  // An edge (v, w), v < w, in v's row: its cost (NaN: to compute) and how many faces it is on
  // (at most 3).
  struct Edge {
    double cost;
    uint32_t w;
    uint8_t faces;
  };
  // A vertex's neighbours [0, size) and how many live faces each shares with it (Neighbours).
  struct Ring {
    std::vector<uint32_t> vertex, faces;
    uint32_t size = 0;
  };

 public:
  Collapser(const std::vector<Vec3>& positions, Array<std::array<uint32_t, 3>> faces,
            const std::atomic<bool>* second_core_free)
      : pos_(positions.begin(), positions.end()),
        faces_(std::move(faces)),
        quadrics_(pos_.size()),
        second_core_free_(second_core_free) {}

  // False if some directed edge is used twice.
  bool Init() {
    // At most three edges per face: the arrays rebuilt every pass never reallocate (a
    // reallocation copies, and fresh pages fault).
    edges_.reserve(3 * faces_.size());
    old_edges_.reserve(3 * faces_.size());
    cands_.reserve(3 * faces_.size());
    BuildRows();
    // next[i]: the vertex after v in the face at rows_[i] of v's row. Both checks below read
    // these instead of the faces, which are scattered over the face array (the border test read
    // every face around b again for each edge a -> b).
    UnzeroedArray<uint32_t> next;
    next.resize(rows_.size());
    for (uint32_t v = 0; v < pos_.size(); ++v) {
      const uint32_t begin = row_start_[v], end = row_start_[v + 1];
      for (uint32_t i = begin; i < end; ++i) {
        const uint32_t w = Next(faces_[rows_[i]], v);
        if (std::find(&next[begin], &next[i], w) != &next[i]) return false;
        next[i] = w;
      }
    }
    for (const auto& t : faces_) {
      const Vec3 n = (pos_[t[1]] - pos_[t[0]]).cross(pos_[t[2]] - pos_[t[0]]).normalized();
      const double d = -n.dot(pos_[t[0]]);
      for (uint32_t v : t) quadrics_[v].AddPlane(n, d, 1.0);
      for (int i = 0; i < 3; ++i) {
        const uint32_t a = t[i], b = t[(i + 1) % 3];
        // a -> b is on an open border iff no face has b -> a.
        bool paired = false;
        for (uint32_t j = row_start_[b]; j < row_start_[b + 1] && !paired; ++j) {
          paired = next[j] == a;
        }
        if (paired) continue;
        const Vec3 m = (pos_[b] - pos_[a]).cross(n);
        if (m.squaredNorm() == 0.0) continue;
        const Vec3 mn = m.normalized();
        const double md = -mn.dot(pos_[a]);
        quadrics_[a].AddPlane(mn, md, kBorderWeight);
        quadrics_[b].AddPlane(mn, md, kBorderWeight);
      }
    }
    return true;
  }

  // The vertex after v in face t (v must be in t).
  static uint32_t Next(const std::array<uint32_t, 3>& t, uint32_t v) {
    return t[0] == v ? t[1] : t[1] == v ? t[2] : t[0];
  }

  void Run(size_t target, EdgeCollapseStats* stats) {
    bool first = true;
    while (faces_.size() > target) {
      if (!first) {
        Renumber();
        BuildRows();
      }
      ClassifyVertices(first);
      if (first) {
        stats->locked_vertices = std::count(complex_.begin(), complex_.end(), 1);
        first = false;
      }
      const size_t collapsed = Pass(target);
      ++stats->passes;
      stats->collapses += static_cast<int64_t>(collapsed);
      if (collapsed == 0) break;
      Compact();
    }
  }

  TriangleMesh Extract() const {
    TriangleMesh out;
    std::vector<int32_t> vmap(pos_.size(), -1);
    out.faces.reserve(faces_.size());
    for (const auto& t : faces_) {
      if (ExactlyDegenerate(pos_[t[0]], pos_[t[1]], pos_[t[2]])) continue;
      std::array<int32_t, 3> tri;
      for (int k = 0; k < 3; ++k) {
        int32_t& m = vmap[t[k]];
        if (m < 0) {
          m = static_cast<int32_t>(out.vertices.size());
          out.vertices.push_back(pos_[t[k]]);
        }
        tri[k] = m;
      }
      out.faces.push_back(tri);
    }
    // Exact sizes: a level's ByteSize is then the same after a serialisation round trip.
    out.vertices.shrink_to_fit();
    out.faces.shrink_to_fit();
    return out;
  }

 private:
  // Vertex -> faces rows of the current faces.
  void BuildRows() {
    row_start_.assign(pos_.size() + 1, 0);
    for (const auto& t : faces_) {
      for (uint32_t v : t) ++row_start_[v + 1];
    }
    for (size_t v = 0; v < pos_.size(); ++v) row_start_[v + 1] += row_start_[v];
    rows_.resize(faces_.size() * 3);
    fill_.assign(row_start_.begin(), row_start_.end() - 1);
    for (size_t f = 0; f < faces_.size(); ++f) {
      for (uint32_t v : faces_[f]) rows_[fill_[v]++] = static_cast<uint32_t>(f);
    }
  }

  // The undirected edges of the current faces, each once as (v, w) with v < w in rows by v
  // (edge_start_, edges_), and per vertex border_ (on an open edge) and complex_ (its faces are
  // not one fan or half-fan, or it is on an edge of more than two faces), from the vertex ->
  // face rows. Only the vertices whose faces the last pass changed (touched_) are scanned: the
  // others have the same faces, hence the same edges and flags, and their rows are copied from
  // the last pass's. An edge's cost depends only on its endpoints' quadrics and positions, so it
  // is kept (from the last pass, found by the other endpoint) unless the last pass moved an
  // endpoint (moved_); NaN marks a cost to compute, which Pass does for the edges it considers.
  void ClassifyVertices(bool first) {
    const size_t nv = pos_.size();
    prefetch_ = faces_.size() >= kPrefetchMinFaces;
    edge_start_.swap(old_edge_start_);
    edges_.swap(old_edges_);
    if (first) {
      border_.assign(nv, 0);
      complex_.assign(nv, 0);
      touched_.assign(nv, 1);
      moved_.assign(nv, 0);
      old_edge_start_.assign(nv + 1, 0);
    }
    edge_start_.resize(nv + 1);
    edges_.clear();
    side_edges_.clear();
    const size_t split = InHalves(nv, [this](int part, size_t begin, size_t end) {
      ClassifyRange(begin, end, part == 0 ? &edges_ : &side_edges_, &scratch_[part]);
    });
    // The second half's rows (numbered from 0) go after the first's.
    const uint32_t base = static_cast<uint32_t>(edges_.size());
    for (size_t v = split; v < nv; ++v) edge_start_[v] += base;
    edges_.insert(edges_.end(), side_edges_.begin(), side_edges_.end());
    edge_start_[nv] = static_cast<uint32_t>(edges_.size());
  }

  // ClassifyVertices for the vertices [begin, end), their rows appended to *out (grown a row
  // at a time and written through a pointer, as in Gather).
  void ClassifyRange(size_t begin, size_t end, UnzeroedArray<Edge>* out, Ring* ring) {
    constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
    size_t written = out->size();
    for (size_t v = begin; v < end; ++v) {
      // A touched vertex's scan reads its faces, elsewhere in the face array: their loads for
      // the vertex a few places ahead are started early (hints only).
      constexpr size_t kAhead = 4;
      if (prefetch_ && v + kAhead < end && touched_[v + kAhead]) {
        for (uint32_t i = row_start_[v + kAhead]; i < row_start_[v + kAhead + 1]; ++i) {
          __builtin_prefetch(&faces_[rows_[i]]);
        }
      }
      edge_start_[v] = static_cast<uint32_t>(written);
      const uint32_t old_begin = old_edge_start_[v], old_end = old_edge_start_[v + 1];
      if (!touched_[v]) {
        out->resize(written + (old_end - old_begin));
        Edge* row = out->data() + written;
        for (uint32_t e = old_begin; e < old_end; ++e) {
          Edge edge = old_edges_[e];
          if (moved_[edge.w]) edge.cost = kUnknown;
          *row++ = edge;
        }
        written += old_end - old_begin;
        continue;
      }
      border_[v] = complex_[v] = 0;
      const uint32_t nf = row_start_[v + 1] - row_start_[v];
      if (nf == 0) continue;
      Gather<false>(v, ring);
      const uint32_t* nb = ring->vertex.data();
      const uint32_t* count = ring->faces.data();
      const uint32_t n = ring->size;
      out->resize(written + n);
      Edge* row = out->data() + written;
      for (uint32_t k = 0; k < n; ++k) {
        const uint32_t c = count[k];
        if (c == 1) border_[v] = 1;
        if (c > 2) complex_[v] = 1;
        const uint32_t w = nb[k];
        if (v < w) {
          double cost = kUnknown;
          if (!moved_[v] && !moved_[w]) {
            for (uint32_t e = old_begin; e < old_end; ++e) {
              if (old_edges_[e].w == w) {
                cost = old_edges_[e].cost;
                break;
              }
            }
          }
          *row++ = Edge{cost, w, static_cast<uint8_t>(std::min<uint32_t>(c, 3))};
        }
      }
      written = static_cast<size_t>(row - out->data());
      // One fan: as many neighbours as faces; one half-fan: one more (two border edges).
      if (n != nf + (border_[v] ? 1u : 0u)) complex_[v] = 1;
    }
    out->resize(written);
  }

  // Runs body(part, begin, end) over [0, n): in two halves, the second on another thread, when
  // the mesh is large and the caller's second core is free, else at once here. Returns where
  // the second part begins (n if there is none). Each part writes only its own vertices' data.
  template <typename Body>
  size_t InHalves(size_t n, const Body& body) {
    const bool two = second_core_free_ != nullptr && faces_.size() >= kTwoThreadMinFaces &&
                     second_core_free_->load(std::memory_order_acquire);
    if (!two) {
      body(0, 0, n);
      return n;
    }
    const size_t m = n / 2;
    std::thread helper;
    try {
      helper = std::thread([&body, m, n] { body(1, m, n); });
    } catch (const std::system_error&) {  // no thread: the second half here, after the first
    }
    body(0, 0, m);
    if (helper.joinable()) {
      helper.join();
    } else {
      body(1, m, n);
    }
    return m;
  }

  // The neighbours of v (unsorted, unique) and how many live faces each shares with v, from
  // the current faces: collapses earlier in the pass rewrite faces in place and mark removed
  // ones dead, so the rows of vertices they did not remove stay exact once dead faces are
  // skipped.
  // Written through raw pointers into buffers sized for the row up front: push_back on member
  // vectors stored and reloaded their ends at every step.
  void Neighbours(uint32_t v, Ring* ring) const { Gather<true>(v, ring); }

  // Neighbours, on the faces of v's row, skipping dead ones if kSkipDead.
  template <bool kSkipDead>
  void Gather(uint32_t v, Ring* ring) const {
    const uint32_t begin = row_start_[v], end = row_start_[v + 1];
    const size_t most = 2 * static_cast<size_t>(end - begin);
    if (ring->vertex.size() < most) {
      ring->vertex.resize(most);
      ring->faces.resize(most);
    }
    uint32_t* vertex = ring->vertex.data();
    uint32_t* faces = ring->faces.data();
    uint32_t n = 0;
    for (uint32_t i = begin; i < end; ++i) {
      if (kSkipDead && dead_[rows_[i]]) continue;
      for (uint32_t w : faces_[rows_[i]]) {
        if (w == v) continue;
        uint32_t k = 0;
        while (k < n && vertex[k] != w) ++k;
        if (k == n) {
          vertex[n] = w;
          faces[n] = 1;
          ++n;
        } else {
          ++faces[k];
        }
      }
    }
    ring->size = n;
  }

  static bool Contains(const std::array<uint32_t, 3>& t, uint32_t v) {
    return t[0] == v || t[1] == v || t[2] == v;
  }

  // Whether a live face of x without y has both a and b.
  bool HasFace(uint32_t x, uint32_t y, uint32_t a, uint32_t b) const {
    for (uint32_t i = row_start_[x]; i < row_start_[x + 1]; ++i) {
      const auto& t = faces_[rows_[i]];
      if (!dead_[rows_[i]] && !Contains(t, y) && Contains(t, a) && Contains(t, b)) return true;
    }
    return false;
  }

  // (b - a).cross(c - a) coordinate by coordinate, as Eigen's cross computes it (the same
  // doubles): copying whole corners, GCC stored them in pieces and reloaded them across the
  // pieces, which stalls (store forwarding); this was the collapse checks' hottest spot.
  static Vec3 Normal(const Vec3& a, const Vec3& b, const Vec3& c) {
    const double ux = b.x() - a.x(), uy = b.y() - a.y(), uz = b.z() - a.z();
    const double vx = c.x() - a.x(), vy = c.y() - a.y(), vz = c.z() - a.z();
    return Vec3(uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx);
  }

  // Whether collapsing u and v into `place` keeps the mesh valid, on the current faces.
  bool Valid(uint32_t u, uint32_t v, const Vec3& place) {
    Neighbours(u, &ring_u_);
    Neighbours(v, &ring_v_);
    const uint32_t* nu = ring_u_.vertex.data();
    const uint32_t* cu = ring_u_.faces.data();
    const uint32_t* nv = ring_v_.vertex.data();
    const uint32_t* cv = ring_v_.faces.data();
    const uint32_t size_u = ring_u_.size, size_v = ring_v_.size;
    const uint32_t* uv = std::find(nu, nu + size_u, v);
    if (uv == nu + size_u) return false;
    const uint32_t edge_faces = cu[uv - nu];
    if (edge_faces > 2) return false;
    const bool border = edge_faces == 1;
    const bool u_border = std::find(cu, cu + size_u, 1u) != cu + size_u;
    const bool v_border = std::find(cv, cv + size_v, 1u) != cv + size_v;
    if (!border && u_border && v_border) return false;  // would pinch the surface
    size_t common = 0;
    uint32_t shared[2] = {0, 0};
    for (uint32_t k = 0; k < size_u; ++k) {
      const uint32_t w = nu[k];
      if (std::find(nv, nv + size_v, w) == nv + size_v) continue;
      if (common < 2) shared[common] = w;
      ++common;
    }
    // Link condition: the only shared neighbours are the opposite vertices of the edge's
    // faces (u and v themselves are in each other's lists, not in common).
    if (common != edge_faces) return false;
    if (size_u + size_v - common - 2 > kMaxValence) return false;
    // A face (u, a, b) and a face (v, a, b) would become the same face. a and b would be
    // neighbours of both u and v: the two shared ones (common = edge_faces <= 2 here).
    if (common == 2 && HasFace(u, v, shared[0], shared[1]) && HasFace(v, u, shared[0], shared[1])) {
      return false;
    }
    // No surrounding face may flip or become degenerate.
    for (uint32_t x : {u, v}) {
      for (uint32_t i = row_start_[x]; i < row_start_[x + 1]; ++i) {
        const auto& t = faces_[rows_[i]];
        if (dead_[rows_[i]] || (Contains(t, u) && Contains(t, v))) continue;
        const Vec3& p0 = pos_[t[0]];
        const Vec3& p1 = pos_[t[1]];
        const Vec3& p2 = pos_[t[2]];
        const Vec3 before = Normal(p0, p1, p2);
        const Vec3 after =
            Normal(t[0] == x ? place : p0, t[1] == x ? place : p1, t[2] == x ? place : p2);
        if (!(before.dot(after) > 0.0)) return false;
      }
    }
    return true;
  }

  // Whether edge e of a's row (a not complex) may be listed for collapse: its other end is not
  // complex, it is on at most two faces, and an interior edge does not join two border vertices
  // (that would pinch the surface).
  bool IsCandidate(uint32_t a, const Edge& e) const {
    const uint32_t b = e.w;
    if (complex_[b] || e.faces > 2) return false;
    return !(e.faces == 2 && border_[a] && border_[b]);
  }

  // The collapsible edges of the vertices [begin, end) (their rows), all costed; those not
  // above `bound` (all when `all`) are appended to *out. Returns how many there are in all.
  size_t AddCandidates(size_t begin, size_t end, const Candidate& bound, bool all,
                       UnzeroedArray<Candidate>* out) {
    // Room for every edge of the range, written through a pointer (as in Gather), then trimmed.
    const size_t listed = out->size();
    out->resize(listed + (edge_start_[end] - edge_start_[begin]));
    Candidate* next = out->data() + listed;
    size_t n = 0;
    for (uint32_t a = static_cast<uint32_t>(begin); a < end; ++a) {
      // An edge to cost reads its far endpoint's quadric and position, elsewhere in the mesh:
      // their loads for the edges a few vertices ahead are started early (hints only).
      constexpr uint32_t kAhead = 4;
      if (prefetch_ && a + kAhead < end) {
        for (uint32_t i = edge_start_[a + kAhead]; i < edge_start_[a + kAhead + 1]; ++i) {
          if (!std::isnan(edges_[i].cost)) continue;
          const uint32_t w = edges_[i].w;
          __builtin_prefetch(&quadrics_[w]);
          __builtin_prefetch(reinterpret_cast<const char*>(&quadrics_[w]) + 64);
          __builtin_prefetch(&pos_[w]);
        }
      }
      if (complex_[a]) continue;
      for (uint32_t i = edge_start_[a]; i < edge_start_[a + 1]; ++i) {
        Edge& e = edges_[i];
        const uint32_t b = e.w;
        if (!IsCandidate(a, e)) continue;
        if (std::isnan(e.cost)) {
          const Quadric q = quadrics_[a] + quadrics_[b];
          e.cost = std::max(0.0, q.Eval(Placement(q, pos_[a], pos_[b])));
        }
        ++n;
        const Candidate c{e.cost, Key(a, b)};
        if (all || !(bound < c)) *next++ = c;
      }
    }
    out->resize(static_cast<size_t>(next - out->data()));
    return n;
  }

  // Appends the candidates AddCandidates left out (those above `bound`; their costs are set).
  void AddCandidatesAbove(size_t begin, size_t end, const Candidate& bound,
                          UnzeroedArray<Candidate>* out) const {
    const size_t listed = out->size();
    out->resize(listed + (edge_start_[end] - edge_start_[begin]));
    Candidate* next = out->data() + listed;
    for (uint32_t a = static_cast<uint32_t>(begin); a < end; ++a) {
      if (complex_[a]) continue;
      for (uint32_t i = edge_start_[a]; i < edge_start_[a + 1]; ++i) {
        const Edge& e = edges_[i];
        if (!IsCandidate(a, e)) continue;
        const Candidate c{e.cost, Key(a, e.w)};
        if (bound < c) *next++ = c;
      }
    }
    out->resize(static_cast<size_t>(next - out->data()));
  }

  // Puts the k smallest candidates of [begin, end of cands_) in order at begin, as
  // nth_element and sort would (the order is total: the same k in the same order), after
  // setting aside, in one sweep, those above an estimate of the k-th smallest taken from every
  // 16th candidate, when that leaves at least k (else all are selected among).
  void SmallestInOrder(size_t begin, size_t k) {
    auto first = cands_.begin() + static_cast<std::ptrdiff_t>(begin);
    auto last = cands_.end();
    const size_t n = cands_.size() - begin;
    if (n >= 65536 && k <= n / 4) {
      sample_.clear();
      for (auto it = first; it < last; it += 16) sample_.push_back(*it);
      const size_t rank = std::min(sample_.size() - 1, k / 16 + k / 64 + 16);
      std::nth_element(sample_.begin(), sample_.begin() + static_cast<std::ptrdiff_t>(rank),
                       sample_.end());
      const Candidate bound = sample_[rank];
      const auto kept =
          std::partition(first, last, [&bound](const Candidate& c) { return !(bound < c); });
      if (static_cast<size_t>(kept - first) >= k) last = kept;
    }
    const auto kth = first + static_cast<std::ptrdiff_t>(k);
    std::nth_element(first, kth - 1, last);
    std::sort(first, kth);
  }

  // One pass of independent collapses; returns how many were made.
  size_t Pass(size_t target) {
    const size_t excess = faces_.size() - target;  // faces to remove
    // Every edge is costed and counted, but only the candidates not above bound_ are listed
    // (all in a first pass): bound_ is the one at kReach times the rank the previous pass
    // ordered to, in that pass's costs, so it is only a hint here, but the listed ones are
    // all the candidates up to it in the total order. Ordering the k cheapest among those
    // not yet ordered therefore gives what it gives on the whole list while that many are
    // listed; when a chunk reaches past them, the others are listed too (AddCandidatesAbove).
    // What is ordered depends only on the set, not on the listing order, so the ordered
    // candidates, and the collapses, are the same. On the 1.1M-face bunny, 41 of the 89
    // passes over all levels listed the rest with kReach = 2 (21 with 3, 9 with 6; no
    // difference in time beyond noise between them).
    const bool all = !has_bound_ || faces_.size() < kBoundMinFaces;
    const Candidate bound = bound_;
    cands_.clear();
    side_cands_.clear();
    size_t counts[2] = {0, 0};
    InHalves(pos_.size(), [&](int part, size_t begin, size_t end) {
      counts[part] = AddCandidates(begin, end, bound, all, part == 0 ? &cands_ : &side_cands_);
    });
    cands_.insert(cands_.end(), side_cands_.begin(), side_cands_.end());
    const size_t total = counts[0] + counts[1];
    if (total == 0) return 0;
    // What this pass changes, for the next pass's ClassifyVertices.
    touched_.assign(pos_.size(), 0);
    moved_.assign(pos_.size(), 0);
    locked_.assign(pos_.size(), 0);
    dead_.assign(faces_.size(), 0);
    removed_faces_ = 0;
    // The cheapest excess / kChunkDivisor candidates (at least 1/32 of all) are ordered and
    // tried in order until the excess is gone; the others wait for a pass with fresh costs.
    // While the pass has collapsed fewer than chunk / kDenseChunk (the cheapest edges lie in
    // clusters, where most share an endpoint with an earlier collapse, or are ones no collapse
    // is allowed on, as in late passes), the next as many are ordered and tried, and so on.
    const size_t chunk =
        std::min(total, std::max<size_t>(std::max<size_t>(1, excess / kChunkDivisor), total / 32));
    const size_t enough = std::max<size_t>(1, chunk / kDenseChunk);
    size_t collapsed = 0;
    size_t begin = 0;  // candidates [0, begin) are ordered
    while (begin < total && removed_faces_ < excess && collapsed < enough) {
      const size_t end = std::min(total, begin + chunk);
      if (end > cands_.size()) {
        // The listed ones are fewer than this chunk needs: the rest join the unordered tail
        // (the costs are those listed, as collapses change no edge's row or cost).
        AddCandidatesAbove(0, pos_.size(), bound, &cands_);
      }
      SmallestInOrder(begin, end - begin);
      collapsed += TakeCollapses(begin, end, excess);
      begin = end;
    }
    // The next pass lists the candidates up to kReach times as far as this one ordered (the
    // listed ones are the cheapest, so a rank among them is a rank among all).
    has_bound_ = faces_.size() - removed_faces_ >= kBoundMinFaces;
    if (!has_bound_) return collapsed;
    const size_t reach = std::min(cands_.size(), kReach * begin);
    const auto at = cands_.begin() + static_cast<std::ptrdiff_t>(reach - 1);
    if (reach > begin) {
      std::nth_element(cands_.begin() + static_cast<std::ptrdiff_t>(begin), at, cands_.end());
    }
    bound_ = *at;
    return collapsed;
  }

  // Collapses candidates [begin, end) in order while faces are in excess. Only the endpoints
  // of a collapse are locked for the rest of the pass (their costs are stale); every check
  // reads the current faces.
  size_t TakeCollapses(size_t begin, size_t end, size_t excess) {
    size_t collapsed = 0;
    for (size_t c = begin; c < end && removed_faces_ < excess; ++c) {
      // The candidates are in cost order, scattered over the mesh: every check of one misses
      // the cache. Loads for the candidates a few places ahead are started early, in three
      // steps (rows' offsets, rows, faces), each from what the previous step brought (hints
      // only; written out here, as GCC drops a call to a function that only prefetches).
      constexpr size_t kRows = 12, kFaces = 6, kCorners = 3;
      if (c + kRows < end) {
        const uint64_t key = cands_[c + kRows].key;
        const uint32_t a = static_cast<uint32_t>(key >> 32), b = static_cast<uint32_t>(key);
        __builtin_prefetch(&row_start_[a]);
        __builtin_prefetch(&row_start_[b]);
        __builtin_prefetch(&quadrics_[b]);
        __builtin_prefetch(&pos_[b]);
      }
      if (c + kFaces < end) {
        const uint64_t key = cands_[c + kFaces].key;
        const uint32_t a = static_cast<uint32_t>(key >> 32), b = static_cast<uint32_t>(key);
        if (!locked_[a] && !locked_[b]) {
          __builtin_prefetch(&rows_[row_start_[a]]);
          __builtin_prefetch(&rows_[row_start_[b]]);
        }
      }
      if (c + kCorners < end) {
        const uint64_t key = cands_[c + kCorners].key;
        const uint32_t a = static_cast<uint32_t>(key >> 32), b = static_cast<uint32_t>(key);
        if (!locked_[a] && !locked_[b]) {
          for (uint32_t x : {a, b}) {
            for (uint32_t i = row_start_[x]; i < row_start_[x + 1]; ++i) {
              __builtin_prefetch(&faces_[rows_[i]]);
            }
          }
        }
      }
      const Candidate& cand = cands_[c];
      const uint32_t a = static_cast<uint32_t>(cand.key >> 32);
      const uint32_t b = static_cast<uint32_t>(cand.key);
      if (locked_[a] || locked_[b]) continue;
      // a and b are as when the edge was costed (a collapse locks what it changes): the same
      // doubles give the same placement.
      const Quadric q = quadrics_[a] + quadrics_[b];
      const Vec3 place = Placement(q, pos_[a], pos_[b]);
      if (!Valid(a, b, place)) continue;
      // Keep a (the smaller index), remove b: b's faces become a's, a's row gains them.
      locked_[a] = locked_[b] = 1;
      moved_[a] = 1;
      touched_[a] = touched_[b] = 1;
      for (uint32_t i = row_start_[b]; i < row_start_[b + 1]; ++i) {
        const uint32_t f = rows_[i];
        if (dead_[f]) continue;
        auto& t = faces_[f];
        for (uint32_t x : t) touched_[x] = 1;  // its faces change (rewritten or removed)
        if (Contains(t, a)) {
          dead_[f] = 1;
          ++removed_faces_;
          continue;
        }
        for (uint32_t& x : t) {
          if (x == b) x = a;
        }
      }
      pos_[a] = place;
      quadrics_[a] = q;
      ++collapsed;
    }
    return collapsed;
  }

  // When at most kRenumberNum / kRenumberDen of the vertices are still on faces, drops the
  // others, numbering the rest in their old order: every comparison of indices (candidate keys,
  // which endpoint stays) is then as before, so the result is the same, and the per-vertex
  // sweeps of later passes cover only vertices still in use. Run between passes, after Compact.
  void Renumber() {
    const size_t nv = pos_.size();
    map_.assign(nv, 0);
    for (const auto& t : faces_) {
      for (uint32_t v : t) map_[v] = 1;
    }
    uint32_t live = 0;
    for (size_t v = 0; v < nv; ++v) live += map_[v];
    if (live * kRenumberDen > nv * kRenumberNum) return;
    // map_[v]: how many vertices on faces come before v (v's new index when it is on one).
    std::vector<uint8_t> on(nv);
    uint32_t next = 0;
    for (size_t v = 0; v < nv; ++v) {
      on[v] = static_cast<uint8_t>(map_[v]);
      map_[v] = next;
      next += on[v];
    }
    for (auto& t : faces_) {
      for (uint32_t& v : t) v = map_[v];
    }
    // The last pass's rows, flags and costs, for the next ClassifyVertices. A removed vertex's
    // neighbours were all touched, so no row kept for an untouched vertex names one; those of
    // touched vertices are only searched for live neighbours (kNone matches none).
    constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
    size_t e_out = 0;
    for (size_t v = 0; v < nv; ++v) {
      if (!on[v]) continue;
      const uint32_t m = map_[v];
      const uint32_t e_begin = edge_start_[v], e_end = edge_start_[v + 1];
      edge_start_[m] = static_cast<uint32_t>(e_out);
      for (uint32_t e = e_begin; e < e_end; ++e) {
        Edge edge = edges_[e];
        edge.w = on[edge.w] ? map_[edge.w] : kNone;
        edges_[e_out++] = edge;
      }
      pos_[m] = pos_[v];
      quadrics_[m] = quadrics_[v];
      border_[m] = border_[v];
      complex_[m] = complex_[v];
      touched_[m] = touched_[v];
      moved_[m] = moved_[v];
    }
    edge_start_[live] = static_cast<uint32_t>(e_out);
    edge_start_.resize(live + 1);
    edges_.resize(e_out);
    pos_.resize(live);
    quadrics_.resize(live);
    border_.resize(live);
    complex_.resize(live);
    touched_.resize(live);
    moved_.resize(live);
    // The bound is a hint only (Pass): any monotone image of it will do.
    const auto a = static_cast<uint32_t>(bound_.key >> 32), b = static_cast<uint32_t>(bound_.key);
    bound_.key = (static_cast<uint64_t>(map_[a]) << 32) | map_[b];
  }

  void Compact() {
    size_t w = 0;
    for (size_t f = 0; f < faces_.size(); ++f) {
      if (!dead_[f]) faces_[w++] = faces_[f];
    }
    faces_.resize(w);
  }

  Array<Vec3> pos_;
  Array<std::array<uint32_t, 3>> faces_;
  Array<Quadric> quadrics_;
  Array<uint32_t> row_start_, rows_, fill_;
  Array<uint32_t> edge_start_, old_edge_start_;
  UnzeroedArray<Edge> edges_, old_edges_;
  Array<uint8_t> border_, complex_;
  Array<uint8_t> touched_, moved_;       // by the last pass: faces changed; position moved
  Ring scratch_[2];                      // of ClassifyRange, per part
  UnzeroedArray<Edge> side_edges_;       // the second part's rows
  UnzeroedArray<Candidate> side_cands_;  // and candidates
  Array<Candidate> sample_;
  const std::atomic<bool>* second_core_free_ = nullptr;
  UnzeroedArray<Candidate> cands_;
  bool prefetch_ = false;    // this pass's scans prefetch (kPrefetchMinFaces)
  Array<uint32_t> map_;      // of Renumber
  Candidate bound_{0.0, 0};  // what the next pass lists up to (Pass), when has_bound_
  bool has_bound_ = false;
  Array<uint8_t> locked_, dead_;
  size_t removed_faces_ = 0;
  Ring ring_u_, ring_v_;  // scratch of Valid
};

}  // namespace

absl::StatusOr<TriangleMesh> SimplifyByEdgeCollapse(const TriangleMesh& mesh, int64_t target_faces,
                                                    EdgeCollapseStats* stats,
                                                    const EdgeCollapseOptions& options) {
  EdgeCollapseStats local;
  if (stats == nullptr) stats = &local;
  *stats = EdgeCollapseStats{};
  if (target_faces < 4) {
    return absl::InvalidArgumentError(
        absl::StrCat("target_faces must be at least 4, got ", target_faces));
  }
  absl::StatusOr<std::vector<char>> keep = NondegenerateFaceMask(mesh);
  if (!keep.ok()) return keep.status();
  Array<std::array<uint32_t, 3>> faces;
  faces.reserve(mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    if (!(*keep)[f]) continue;
    const auto& t = mesh.faces[f];
    faces.push_back(
        {static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]), static_cast<uint32_t>(t[2])});
  }
  if (faces.empty()) return absl::FailedPreconditionError("the mesh has no non-degenerate faces");
  Collapser collapser(mesh.vertices, std::move(faces), options.second_core_free);
  if (!collapser.Init()) {
    return absl::FailedPreconditionError("the mesh is not an oriented edge-manifold");
  }
  collapser.Run(static_cast<size_t>(target_faces), stats);
  TriangleMesh out = collapser.Extract();
  for (const Vec3& p : out.vertices) {
    if (!p.allFinite()) return absl::InternalError("simplification produced a non-finite vertex");
  }
  if (out.faces.empty()) return absl::InternalError("simplification left no faces");
  return out;
}

}  // namespace graspd
