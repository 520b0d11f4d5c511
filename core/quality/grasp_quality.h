// Q_mu: distance from the origin to the nearest facet hyperplane of the convex hull of the
// grasp's wrenches when the origin is strictly inside, else 0 (SPEC.md). This is the
// production evaluator; qhull_quality.h holds the qhull oracle it is tested against.
//
//   QualityEvaluator evaluator;  // one per thread: it keeps scratch space
//   QualityResult q = evaluator.Evaluate(wrenches);
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "absl/types/span.h"
#include "core/common/eigen_types.h"

namespace graspd {

// Margins at or below this count as "origin on the boundary": Q = 0 (as the reference does).
inline constexpr double kForceClosureMargin = 1e-12;

struct QualityResult {
  double q = 0.0;             // Q_mu >= 0
  bool force_closed = false;  // q > 0
  // A unit direction u in wrench space certifying the answer:
  // force-closed: the outward normal of the nearest facet, so max_i <u, w_i> == q (QualityEvaluator
  // reports q as exactly that support value; the facet plane's own offset is within 1e-11 * the
  // wrench scale of it);
  // not force-closed: a separating direction, max_i <u, w_i> <= kForceClosureMargin (plus at
  // most 1e-11 * max_i ||w_i|| when the origin lies on the boundary up to that tolerance);
  // zero if the hull is flat.
  // Hill climbing reuses it to bound neighbouring grasps (see QualityUpperBound).
  Vec6 witness = Vec6::Zero();
};

// Exact Q_mu without building the whole hull: an expanding inner polytope (in the spirit of
// Zheng 2013 / EPA) that first grows until it contains the origin (or proves the origin is
// outside) and then only refines the facets nearest the origin. Not thread-safe: use one
// evaluator per thread.
class QualityEvaluator {
 public:
  QualityEvaluator();
  ~QualityEvaluator();
  QualityEvaluator(QualityEvaluator&&) noexcept;
  QualityEvaluator& operator=(QualityEvaluator&&) noexcept;

  // @pre wrenches.size() >= 1, every entry finite.
  QualityResult Evaluate(absl::Span<const Vec6> wrenches);

  // As above, and also appends to *extra_directions (if not null) up to max_extra more unit
  // bound directions: the outward unit normals of the final inner polytope's facets nearest the
  // origin (smallest plane offset first), the witness's own facet left out. Any unit u gives
  // Q <= h(u) = SupportValue(wrenches, u) (QualityUpperBound), and these are the ones whose
  // h(u) tends to be closest to Q, so they sharpen bounds on neighbouring grasps. They are
  // by-products of the evaluation (no extra hull work; the cost is a partial sort of the
  // polytope's ~100 facets). For a force-closed grasp each offset is >= Q and h(u) >= Q; for a
  // grasp that is not force-closed they are the facets the origin is furthest beyond first.
  // Nothing is appended for a flat hull (n < 7 or dimension < 6), nor in the rare case that
  // the exhaustive fallback answered. Existing entries are left alone.
  QualityResult Evaluate(absl::Span<const Vec6> wrenches, std::vector<Vec6>* extra_directions,
                         int max_extra);

  // The slow exact fallback Evaluate uses if the fast path ever fails (exposed for tests):
  // enumerates all 6-subsets, so it is only run for at most 28 wrenches; for more it returns
  // nullopt.
  std::optional<QualityResult> EvaluateExhaustive(absl::Span<const Vec6> wrenches);

  // Diagnostics (tests, benchmarks): how often the fast path had to be re-run with coarser
  // tolerances, how often the exhaustive fallback was needed, and the work done.
  struct Stats {
    long long evaluations = 0;
    long long retries = 0;
    long long fallbacks = 0;
    long long points_added = 0;     // beyond the initial simplices
    long long facets_created = 0;   // including the initial simplices'
    long long planes_computed = 0;  // hyperplanes solved from 6 vertices (not derived)
  };
  const Stats& stats() const;

 private:
  void AppendNearestFacetNormals(std::vector<Vec6>* out, int max_count);

  struct Workspace;
  std::unique_ptr<Workspace> workspace_;
  mutable Stats stats_;
};

// Support function h(u) = max_i <u, w_i>.
double SupportValue(absl::Span<const Vec6> wrenches, const Vec6& direction);

// An upper bound on Q_mu from any unit directions: Q <= min_u h(u). If the minimum is <= the
// margin, the grasp is certainly not force-closed and Q is exactly 0. Cheap: |W|*|U| dot products.
double QualityUpperBound(absl::Span<const Vec6> wrenches, absl::Span<const Vec6> unit_directions);

}  // namespace graspd
