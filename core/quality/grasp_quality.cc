#include "core/quality/grasp_quality.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace graspd {
namespace {

// Tolerances, relative to the wrench scale S = max_i ||w_i||.
// A point counts as beyond a facet only if it is more than kVisibleRel * S above its plane:
// far above rounding (~1e-15 S), far below anything the reference tolerance can see.
constexpr double kVisibleRel = 1e-11;
// All wrenches within kFlatRel * S of a 5-D affine subspace: the hull is flat (Q <= that).
constexpr double kFlatRel = 1e-9;
// A pivot below this (relative to S) makes a facet's hyperplane ill-defined.
constexpr double kPivotRel = 1e-13;
// A plane derived from its parents' is kept if all 6 vertices are within this of it.
constexpr double kPlaneCheckRel = 1e-13;
// Bound on plane recomputations per evaluation (each makes one facet exact; defensive).
constexpr int kMaxRecomputed = 100000;
// The brute-force fallback enumerates all 6-subsets: fine up to ~2.5e5 of them.
constexpr size_t kBruteForceMaxPoints = 28;
// Visibility tolerances tried in turn: the fast path is re-run with a coarser one if its inner
// polytope becomes inconsistent (never seen in testing), before the brute-force fallback.
constexpr double kRetryVisibleRel[] = {kVisibleRel, 1e-9, 1e-8};

struct Facet {
  std::array<int, 6> v;   // vertex (wrench) indices
  std::array<int, 6> nb;  // nb[i]: the facet across the ridge that omits v[i]
  Vec6 a;                 // unit outward normal
  double b = 0.0;         // a . x = b on the facet; interior has a . x < b
  int tested_epoch = -1;  // last AddPoint that tested this facet for visibility
  bool visible = false;   // valid when tested_epoch is the current epoch
  double height = 0.0;    // a . p - b for the point being added, same validity
  bool alive = false;
  bool exact = false;  // plane computed from the vertices (not derived from the parents')
};

// A ridge of a new facet: all its vertices but the one in `slot` (the ridge's other vertex is
// the new point, in `apex_slot`).
struct RidgeRecord {
  uint64_t key;  // XOR of VertexKey over the ridge's 4 old vertices
  int facet;
  int slot;
  int apex_slot;
  bool matched;
};

// Key of a vertex index whose XOR over a set of vertices identifies the set: a bit when there
// are at most 64 points (exact), else a Zobrist-style random word (splitmix64), whose rare
// collisions SameRidge rules out.
uint64_t RandomVertexKey(int index) {
  uint64_t z = static_cast<uint64_t>(index) + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct HorizonRecord {
  int visible_facet;
  int slot;
  int outside_facet;
  double dv;  // height of the new point above the visible facet
  double dg;  // and above the outside facet
};

}  // namespace

struct QualityEvaluator::Workspace {
  const Vec6* points = nullptr;
  int n = 0;
  double scale = 1.0;
  double eps = 0.0;
  Vec6 interior = Vec6::Zero();
  std::vector<Facet> facets;
  std::vector<int> free_facets;
  std::vector<char> in_hull;
  std::vector<int> stack;
  std::vector<int> visible;
  std::vector<HorizonRecord> horizon;
  std::vector<RidgeRecord> ridges;
  std::vector<int> table;
  std::vector<Vec6> residuals;
  int epoch = 0;
  // After a kDone Run: whether `facets` holds the final inner polytope, and the facet whose
  // normal is the witness (-1 if none).
  bool polytope_valid = false;
  int witness_facet = -1;
  std::vector<std::pair<double, int>> ranked;
  long long points_added = 0;
  long long facets_created = 0;
  mutable long long planes_computed = 0;

  int NewFacet() {
    int id;
    if (!free_facets.empty()) {
      id = free_facets.back();
      free_facets.pop_back();
    } else {
      id = static_cast<int>(facets.size());
      facets.emplace_back();
    }
    ++facets_created;
    facets[static_cast<size_t>(id)].alive = true;
    facets[static_cast<size_t>(id)].tested_epoch = -1;
    return id;
  }

  // The hyperplane through the facet's 6 vertices, oriented away from `interior`.
  bool ComputePlane(Facet* f) const {
    ++planes_computed;
    const Vec6& p0 = points[f->v[0]];
    double m[5][6];
    for (int r = 0; r < 5; ++r) {
      const Vec6& p = points[f->v[static_cast<size_t>(r) + 1]];
      for (int c = 0; c < 6; ++c) m[r][c] = p[c] - p0[c];
    }
    // Gaussian elimination with full pivoting (columns swapped in place, `perm` remembers the
    // original column of each); the column left over is the free one.
    int perm[6] = {0, 1, 2, 3, 4, 5};
    const double min_pivot = kPivotRel * scale;
    for (int r = 0; r < 5; ++r) {
      int best_row = r;
      int best_col = r;
      double best = -1.0;
      for (int i = r; i < 5; ++i) {
        for (int j = r; j < 6; ++j) {
          const double x = std::abs(m[i][j]);
          const bool better = x > best;
          best = better ? x : best;
          best_row = better ? i : best_row;
          best_col = better ? j : best_col;
        }
      }
      if (best < min_pivot) return false;
      if (best_row != r) {
        for (int c = 0; c < 6; ++c) std::swap(m[r][c], m[best_row][c]);
      }
      if (best_col != r) {
        for (int i = 0; i < 5; ++i) std::swap(m[i][r], m[i][best_col]);
        std::swap(perm[r], perm[best_col]);
      }
      const double inv_pivot = 1.0 / m[r][r];
      for (int i = r + 1; i < 5; ++i) {
        const double factor = m[i][r] * inv_pivot;
        for (int j = r + 1; j < 6; ++j) m[i][j] -= factor * m[r][j];
      }
    }
    double y[6];
    y[5] = 1.0;
    for (int r = 4; r >= 0; --r) {
      double s = m[r][5];
      for (int j = r + 1; j < 5; ++j) s += m[r][j] * y[j];
      y[r] = -s / m[r][r];
    }
    Vec6 a;
    for (int c = 0; c < 6; ++c) a[perm[c]] = y[c];
    a.normalize();
    double b = 0.0;
    for (int i = 0; i < 6; ++i) b += a.dot(points[f->v[static_cast<size_t>(i)]]);
    b /= 6.0;
    const double side = a.dot(interior) - b;
    if (std::abs(side) < eps) return false;  // the interior point should be well inside
    if (side > 0) {
      a = -a;
      b = -b;
    }
    f->a = a;
    f->b = b;
    f->exact = true;
    return true;
  }

  // The plane of new facet f = ridge + p, where the ridge is shared by the visible facet vf
  // (p above it by dv > 0) and the outside facet of (p at dg <= eps): the normal lies in the
  // span of the two parents' normals, a ~ dv a_of - dg a_vf. Cheap; verified against the
  // vertices, and recomputed from them if the check fails.
  bool DerivePlane(Facet* f, const Facet& vf, const Facet& of, double dv, double dg) const {
    Vec6 a = dv * of.a - dg * vf.a;
    const double norm = a.norm();
    if (norm > 0) {
      a /= norm;
      double lo = std::numeric_limits<double>::infinity();
      double hi = -lo;
      double sum = 0.0;
      for (int i = 0; i < 6; ++i) {
        const double d = a.dot(points[f->v[static_cast<size_t>(i)]]);
        lo = std::min(lo, d);
        hi = std::max(hi, d);
        sum += d;
      }
      const double b = sum / 6.0;
      if (hi - lo <= kPlaneCheckRel * scale && a.dot(interior) - b < -eps) {
        f->a = a;
        f->b = b;
        f->exact = false;
        return true;
      }
    }
    return ComputePlane(f);
  }

  // Greedy affinely independent 7-subset; false if the points are (nearly) flat.
  bool InitialSimplex(std::array<int, 7>* simplex) {
    Vec6 mean = Vec6::Zero();
    for (int i = 0; i < n; ++i) mean += points[i];
    mean /= static_cast<double>(n);
    int first = 0;
    double far = -1.0;
    for (int i = 0; i < n; ++i) {
      const double d = (points[i] - mean).squaredNorm();
      if (d > far) {
        far = d;
        first = i;
      }
    }
    (*simplex)[0] = first;
    residuals.resize(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) residuals[static_cast<size_t>(i)] = points[i] - points[first];
    Vec6 basis[6];
    const double flat = kFlatRel * scale;
    for (int d = 0; d < 6; ++d) {
      int best = -1;
      double best_norm = -1.0;
      for (int i = 0; i < n; ++i) {
        const double r = residuals[static_cast<size_t>(i)].squaredNorm();
        if (r > best_norm) {
          best_norm = r;
          best = i;
        }
      }
      if (best < 0 || std::sqrt(best_norm) <= flat) return false;
      Vec6 q = residuals[static_cast<size_t>(best)];
      for (int j = 0; j < d; ++j) q -= basis[j].dot(q) * basis[j];  // re-orthogonalise
      q.normalize();
      basis[d] = q;
      (*simplex)[static_cast<size_t>(d) + 1] = best;
      for (int i = 0; i < n; ++i) {
        Vec6& r = residuals[static_cast<size_t>(i)];
        r -= q.dot(r) * q;
      }
    }
    return true;
  }

  bool bit_keys = true;  // n <= 64: VertexKey is a bit, ridge keys are exact

  uint64_t VertexKey(int index) const {
    return bit_keys ? uint64_t{1} << index : RandomVertexKey(index);
  }

  // Whether two ridge records name the same 4 old vertices.
  bool SameRidge(const RidgeRecord& l, const RidgeRecord& r) const {
    const Facet& fl = facets[static_cast<size_t>(l.facet)];
    const Facet& fr = facets[static_cast<size_t>(r.facet)];
    for (int i = 0; i < 6; ++i) {
      if (i == l.slot || i == l.apex_slot) continue;
      bool found = false;
      for (int j = 0; j < 6; ++j) {
        if (j != r.slot && j != r.apex_slot &&
            fr.v[static_cast<size_t>(j)] == fl.v[static_cast<size_t>(i)])
          found = true;
      }
      if (!found) return false;
    }
    return true;
  }

  // Beneath-beyond step: adds point p, which is beyond facet f0.
  bool AddPoint(int p, int f0) {
    ++epoch;
    const Vec6& x = points[p];
    const double dv0 = facets[static_cast<size_t>(f0)].a.dot(x) - facets[static_cast<size_t>(f0)].b;
    visible.clear();
    stack.clear();
    horizon.clear();
    ridges.clear();
    Facet& start = facets[static_cast<size_t>(f0)];
    start.tested_epoch = epoch;
    start.visible = true;
    start.height = dv0;
    stack.push_back(f0);
    while (!stack.empty()) {
      const int id = stack.back();
      stack.pop_back();
      visible.push_back(id);
      for (int s = 0; s < 6; ++s) {
        const int g = facets[static_cast<size_t>(id)].nb[static_cast<size_t>(s)];
        Facet& fg = facets[static_cast<size_t>(g)];
        if (fg.tested_epoch != epoch) {
          fg.tested_epoch = epoch;
          fg.height = fg.a.dot(x) - fg.b;
          fg.visible = fg.height > eps;
          if (fg.visible) stack.push_back(g);
        }
        if (!fg.visible) {
          horizon.push_back({id, s, g, facets[static_cast<size_t>(id)].height, fg.height});
        }
      }
    }
    // One new facet per horizon ridge: the visible facet's vertices with p in the slot of the
    // vertex the ridge omits, so slot `slot` of the new facet faces the outside facet.
    for (const HorizonRecord& h : horizon) {
      const int id = NewFacet();
      Facet& nf = facets[static_cast<size_t>(id)];
      const Facet& vf = facets[static_cast<size_t>(h.visible_facet)];
      nf.v = vf.v;
      nf.v[static_cast<size_t>(h.slot)] = p;
      nf.nb.fill(-1);
      nf.nb[static_cast<size_t>(h.slot)] = h.outside_facet;
      Facet& of = facets[static_cast<size_t>(h.outside_facet)];
      if (!DerivePlane(&nf, vf, of, h.dv, h.dg)) return false;
      bool linked = false;
      for (int s = 0; s < 6; ++s) {
        if (of.nb[static_cast<size_t>(s)] == h.visible_facet) {
          of.nb[static_cast<size_t>(s)] = id;
          linked = true;
          break;
        }
      }
      if (!linked) return false;
      uint64_t facet_key = 0;
      for (int t = 0; t < 6; ++t) facet_key ^= VertexKey(nf.v[static_cast<size_t>(t)]);
      const uint64_t apex_key = VertexKey(p);
      for (int t = 0; t < 6; ++t) {
        if (t == h.slot) continue;
        ridges.push_back(
            {facet_key ^ apex_key ^ VertexKey(nf.v[static_cast<size_t>(t)]), id, t, h.slot, false});
      }
    }
    // Pair the new facets' ridges through a small open-addressing table on the 4-vertex keys.
    int table_bits = 6;
    while ((size_t{1} << table_bits) < 2 * ridges.size()) ++table_bits;
    const size_t table_size = size_t{1} << table_bits;
    table.assign(table_size, -1);
    size_t matched = 0;
    for (size_t r = 0; r < ridges.size(); ++r) {
      const uint64_t key = ridges[r].key;
      size_t slot = static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> (64 - table_bits));
      while (true) {
        const int other = table[slot];
        if (other < 0) {
          table[slot] = static_cast<int>(r);
          break;
        }
        RidgeRecord& o = ridges[static_cast<size_t>(other)];
        if (o.key == key) {
          // Three facets on one ridge (not a manifold), or a hash collision.
          if (o.matched || (!bit_keys && !SameRidge(o, ridges[r]))) return false;
          o.matched = true;
          ++matched;
          facets[static_cast<size_t>(o.facet)].nb[static_cast<size_t>(o.slot)] = ridges[r].facet;
          facets[static_cast<size_t>(ridges[r].facet)].nb[static_cast<size_t>(ridges[r].slot)] =
              o.facet;
          break;
        }
        slot = (slot + 1) & (table_size - 1);
      }
    }
    if (2 * matched != ridges.size()) return false;
    for (const int id : visible) {
      facets[static_cast<size_t>(id)].alive = false;
      free_facets.push_back(id);
    }
    in_hull[static_cast<size_t>(p)] = 1;
    ++points_added;
    return true;
  }

  // The slow exact path, for when the incremental polytope cannot be kept consistent (never
  // seen in testing): every 6-subset whose hyperplane supports all the points is a facet plane
  // (up to eps); Q is the smallest offset among them if all are positive. O(n^6 / 720) plane
  // computations, so only used up to kBruteForceMaxPoints points.
  bool BruteForce(absl::Span<const Vec6> wrenches, QualityResult* result) {
    *result = QualityResult();
    if (!Prepare(wrenches, kVisibleRel)) return true;  // flat
    std::array<int, 7> simplex;
    if (!InitialSimplex(&simplex)) return true;  // flat
    interior.setZero();
    for (const int i : simplex) interior += points[i];
    interior /= 7.0;
    double best_b = std::numeric_limits<double>::infinity();
    Vec6 best_a = Vec6::Zero();
    Facet f;
    std::array<int, 6>& v = f.v;
    for (v[0] = 0; v[0] < n; ++v[0]) {
      for (v[1] = v[0] + 1; v[1] < n; ++v[1]) {
        for (v[2] = v[1] + 1; v[2] < n; ++v[2]) {
          for (v[3] = v[2] + 1; v[3] < n; ++v[3]) {
            for (v[4] = v[3] + 1; v[4] < n; ++v[4]) {
              for (v[5] = v[4] + 1; v[5] < n; ++v[5]) {
                if (!ComputePlane(&f) || f.b >= best_b) continue;
                bool supporting = true;
                for (int i = 0; i < n && supporting; ++i) {
                  supporting = f.a.dot(points[i]) <= f.b + eps;
                }
                if (supporting) {
                  best_b = f.b;
                  best_a = f.a;
                }
              }
            }
          }
        }
      }
    }
    if (!std::isfinite(best_b)) return false;
    result->witness = best_a;
    if (best_b > kForceClosureMargin) {
      result->q = SupportValue(absl::Span<const Vec6>(points, static_cast<size_t>(n)), best_a);
      result->force_closed = true;
    }
    return true;
  }

  // Sets up the tolerances; false if the input is trivially flat.
  bool Prepare(absl::Span<const Vec6> wrenches, double visible_rel) {
    points = wrenches.data();
    n = static_cast<int>(wrenches.size());
    scale = 0.0;
    for (int i = 0; i < n; ++i) scale = std::max(scale, points[i].norm());
    eps = visible_rel * scale;
    bit_keys = n <= 64;
    return n >= 7 && scale > 0.0;
  }

  enum class Outcome { kDone, kFailed };

  Outcome Run(absl::Span<const Vec6> wrenches, double visible_rel, QualityResult* result) {
    *result = QualityResult();
    polytope_valid = false;
    witness_facet = -1;
    if (!Prepare(wrenches, visible_rel)) return Outcome::kDone;  // flat
    facets.clear();
    free_facets.clear();
    in_hull.assign(static_cast<size_t>(n), 0);
    epoch = 0;

    std::array<int, 7> simplex;
    if (!InitialSimplex(&simplex)) return Outcome::kDone;  // flat: Q = 0, witness 0
    interior.setZero();
    for (const int i : simplex) interior += points[i];
    interior /= 7.0;
    for (int f = 0; f < 7; ++f) {
      const int id = NewFacet();
      Facet& facet = facets[static_cast<size_t>(id)];
      int s = 0;
      for (int j = 0; j < 7; ++j) {
        if (j == f) continue;
        facet.v[static_cast<size_t>(s)] = simplex[static_cast<size_t>(j)];
        facet.nb[static_cast<size_t>(s)] = j;  // the facet omitting vertex j
        ++s;
      }
      if (!ComputePlane(&facet)) return Outcome::kFailed;
    }
    for (const int i : simplex) in_hull[static_cast<size_t>(i)] = 1;
    polytope_valid = true;

    for (int iteration = 0, recomputed = 0; iteration <= n; ++iteration) {
      int nearest = -1;
      double nearest_b = std::numeric_limits<double>::infinity();
      for (size_t id = 0; id < facets.size(); ++id) {
        if (facets[id].alive && facets[id].b < nearest_b) {
          nearest_b = facets[id].b;
          nearest = static_cast<int>(id);
        }
      }
      Facet& nf = facets[static_cast<size_t>(nearest)];
      if (!nf.exact) {
        // Decisions and answers use planes computed from the vertices themselves.
        if (!ComputePlane(&nf) || ++recomputed > kMaxRecomputed) return Outcome::kFailed;
        --iteration;
        continue;
      }
      const Vec6 a = nf.a;
      int support = 0;
      double h = -std::numeric_limits<double>::infinity();
      for (int i = 0; i < n; ++i) {
        const double d = a.dot(points[i]);
        if (d > h) {
          h = d;
          support = i;
        }
      }
      if (h <= kForceClosureMargin) {
        // A separating (or touching) direction: the origin is not strictly inside.
        result->witness = a;
        witness_facet = nearest;
        return Outcome::kDone;
      }
      if (h <= nearest_b + eps) {
        // The nearest inner facet supports the whole set: its plane is a facet plane of the
        // hull, so nearest_b <= Q <= h <= nearest_b + eps. Q is reported as h, so that the
        // witness's support value is exactly q.
        result->witness = a;
        witness_facet = nearest;
        if (nearest_b > kForceClosureMargin) {
          result->q = h;
          result->force_closed = true;
        }
        return Outcome::kDone;
      }
      if (in_hull[static_cast<size_t>(support)]) return Outcome::kFailed;
      if (!AddPoint(support, nearest)) return Outcome::kFailed;
    }
    return Outcome::kFailed;
  }
};

// (Defined out of line to keep Workspace's main loop above readable.)
void QualityEvaluator::AppendNearestFacetNormals(std::vector<Vec6>* out, int max_count) {
  Workspace& ws = *workspace_;
  if (out == nullptr || max_count <= 0 || !ws.polytope_valid) return;
  ws.ranked.clear();
  for (size_t id = 0; id < ws.facets.size(); ++id) {
    const Facet& f = ws.facets[id];
    if (f.alive && static_cast<int>(id) != ws.witness_facet) {
      ws.ranked.emplace_back(f.b, static_cast<int>(id));
    }
  }
  const size_t k = std::min(ws.ranked.size(), static_cast<size_t>(max_count));
  std::partial_sort(ws.ranked.begin(), ws.ranked.begin() + static_cast<std::ptrdiff_t>(k),
                    ws.ranked.end());
  for (size_t i = 0; i < k; ++i) {
    // Derived planes are unit up to rounding; renormalise so that callers get unit vectors.
    out->push_back(ws.facets[static_cast<size_t>(ws.ranked[i].second)].a.normalized());
  }
}

QualityEvaluator::QualityEvaluator() : workspace_(std::make_unique<Workspace>()) {}
QualityEvaluator::~QualityEvaluator() = default;
QualityEvaluator::QualityEvaluator(QualityEvaluator&&) noexcept = default;
QualityEvaluator& QualityEvaluator::operator=(QualityEvaluator&&) noexcept = default;

QualityResult QualityEvaluator::Evaluate(absl::Span<const Vec6> wrenches) {
  return Evaluate(wrenches, nullptr, 0);
}

QualityResult QualityEvaluator::Evaluate(absl::Span<const Vec6> wrenches,
                                         std::vector<Vec6>* extra_directions, int max_extra) {
  ++stats_.evaluations;
  QualityResult result;
  for (const double visible_rel : kRetryVisibleRel) {
    if (workspace_->Run(wrenches, visible_rel, &result) == Workspace::Outcome::kDone) {
      AppendNearestFacetNormals(extra_directions, max_extra);
      return result;
    }
    ++stats_.retries;
  }
  workspace_->polytope_valid = false;
  ++stats_.fallbacks;
  if (std::optional<QualityResult> exact = EvaluateExhaustive(wrenches)) return *exact;
  // Not expected to happen: report the grasp as not force-closed (conservative for a search
  // that maximises Q), with no witness.
  return QualityResult();
}

std::optional<QualityResult> QualityEvaluator::EvaluateExhaustive(absl::Span<const Vec6> wrenches) {
  if (wrenches.size() > kBruteForceMaxPoints) return std::nullopt;
  QualityResult result;
  if (!workspace_->BruteForce(wrenches, &result)) return std::nullopt;
  return result;
}

const QualityEvaluator::Stats& QualityEvaluator::stats() const {
  stats_.points_added = workspace_->points_added;
  stats_.facets_created = workspace_->facets_created;
  stats_.planes_computed = workspace_->planes_computed;
  return stats_;
}

double SupportValue(absl::Span<const Vec6> wrenches, const Vec6& direction) {
  double h = -std::numeric_limits<double>::infinity();
  for (const Vec6& w : wrenches) h = std::max(h, direction.dot(w));
  return h;
}

double QualityUpperBound(absl::Span<const Vec6> wrenches, absl::Span<const Vec6> unit_directions) {
  double bound = std::numeric_limits<double>::infinity();
  for (const Vec6& u : unit_directions) bound = std::min(bound, SupportValue(wrenches, u));
  return bound;
}

}  // namespace graspd
