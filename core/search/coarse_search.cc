#include "core/search/coarse_search.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/search/initialization.h"
#include "core/search/kmeans.h"
#include "core/search/support_table.h"

namespace graspd {
namespace {

// C(n, k), or limit + 1 if that is larger.
int64_t BinomialUpTo(int n, int k, int64_t limit) {
  if (k < 0 || k > n) return 0;
  int64_t c = 1;
  for (int i = 1; i <= k; ++i) {
    c = c * (n - k + i) / i;  // exact: c * (n-k+i) is divisible by i at every step
    if (c > limit) return limit + 1;
  }
  return c;
}

// A tuple's place in the search, indexed by its lexicographic rank.
struct Tuple {
  double penalty;
  int directions;  // bound directions the bound used; -1: Q = 0 is proven, theta is exact
  std::array<int16_t, kMaxContacts> local;
};

// What the heap orders: 16 bytes, so the heap's hundreds of thousands of entries stay in cache
// far better than whole tuples (the heap's comparisons were the search's largest cost).
struct Entry {
  double ub_theta;  // upper bound on theta (exact when directions < 0)
  int32_t order;    // lexicographic rank of the tuple
};

// Heap order: larger bound first, then the lexicographically first tuple.
bool LowerPriority(const Entry& a, const Entry& b) {
  return a.ub_theta < b.ub_theta || (a.ub_theta == b.ub_theta && a.order > b.order);
}

struct Accepted {
  double theta;
  int64_t order;
  GraspFaces faces;
};

bool Before(const Accepted& a, const Accepted& b) {
  return a.theta > b.theta || (a.theta == b.theta && a.order < b.order);
}

// later[i]: the positions j > i in `faces` whose midpoints are at most `max_distance` from face
// i's, ascending (every j > i when max_distance is infinite).
using LaterNeighbours = std::vector<std::vector<int32_t>>;

LaterNeighbours FindLaterNeighbours(const ContactSurface& surface,
                                    const std::vector<int32_t>& faces, double max_distance) {
  const int n = static_cast<int>(faces.size());
  const double limit2 = max_distance * max_distance;
  LaterNeighbours later(n);
  for (int i = 0; i < n; ++i) {
    const Vec3& p = surface.midpoint(faces[i]);
    for (int j = i + 1; j < n; ++j) {
      if (std::isinf(max_distance) || (surface.midpoint(faces[j]) - p).squaredNorm() <= limit2) {
        later[i].push_back(j);
      }
    }
  }
  return later;
}

// Calls visit(c) for every m-tuple c[0] < ... < c[m-1] of positions whose every two are
// neighbours, in lexicographic order, until visit returns false; returns false if it did.
template <typename Visit>
bool ExtendTuples(const LaterNeighbours& later, int m, int depth,
                  const std::vector<int32_t>& candidates, std::array<int, kMaxContacts>& c,
                  std::array<std::vector<int32_t>, kMaxContacts>& scratch, Visit& visit) {
  for (int32_t x : candidates) {
    c[depth] = x;
    if (depth + 1 == m) {
      if (!visit(c)) return false;
      continue;
    }
    // Candidates for c[depth + 1]: neighbours of every contact so far, all after x.
    std::vector<int32_t>& next = scratch[depth + 1];
    next.clear();
    std::set_intersection(candidates.begin(), candidates.end(), later[x].begin(), later[x].end(),
                          std::back_inserter(next));
    if (static_cast<int>(next.size()) < m - depth - 1) continue;
    if (!ExtendTuples(later, m, depth + 1, next, c, scratch, visit)) return false;
  }
  return true;
}

template <typename Visit>
void ForEachTuple(const LaterNeighbours& later, int m, Visit visit) {
  std::vector<int32_t> all(later.size());
  std::iota(all.begin(), all.end(), 0);
  std::array<int, kMaxContacts> c{};
  std::array<std::vector<int32_t>, kMaxContacts> scratch;
  ExtendTuples(later, m, 0, all, c, scratch, visit);
}

// The number of tuples ForEachTuple visits, or limit + 1 if that is larger.
int64_t CountTuplesUpTo(const LaterNeighbours& later, int m, int64_t limit) {
  int64_t count = 0;
  ForEachTuple(later, m, [&](const std::array<int, kMaxContacts>&) { return ++count <= limit; });
  return count;
}

// The search of BestCoarseGrasps over the `num_tuples` tuples ForEachTuple(later, m) visits.
absl::StatusOr<std::vector<GraspFaces>> SearchTuples(LevelObjective& objective, uint64_t seed,
                                                     int count, const std::vector<int32_t>& faces,
                                                     const std::vector<Vec6>& keys,
                                                     const LaterNeighbours& later,
                                                     int64_t num_tuples, const StopToken* stop) {
  const int m = objective.params().contacts;
  const int clusters = std::max(6, m);
  const std::vector<int> label = KMeansClusters(keys, clusters, seed);

  SupportTable table;
  table.Reset(faces);  // ascending, so a tuple's local indices are positions in `faces`
  for (int axis = 0; axis < 6; ++axis) {
    for (double sign : {1.0, -1.0}) {
      Vec6 u = Vec6::Zero();
      u[axis] = sign;
      table.AddDirection(u, objective);
    }
  }

  // Every tuple, lexicographically, with a first bound from the axis directions.
  std::vector<Tuple> tuples;
  tuples.reserve(static_cast<size_t>(num_tuples));
  std::vector<Entry> heap;
  heap.reserve(static_cast<size_t>(num_tuples));
  std::array<int32_t, kMaxContacts> sorted{};
  const auto sorted_span = absl::MakeConstSpan(sorted.data(), m);
  bool cancelled = false;
  int32_t order = 0;  // num_tuples <= kMaxCoarseTuples
  ForEachTuple(later, m, [&](const std::array<int, kMaxContacts>& c) {
    if ((order & 4095) == 0 && stop != nullptr && stop->StopRequested()) {
      cancelled = true;
      return false;
    }
    Tuple t;
    Entry e{0.0, order++};
    for (int i = 0; i < m; ++i) {
      sorted[i] = faces[c[i]];
      t.local[i] = static_cast<int16_t>(c[i]);
    }
    t.penalty = objective.Penalty(objective.SortedReachability(sorted_span));
    const double bound = table.UpperBound(c.data(), m);
    if (bound <= kForceClosureMargin) {
      e.ub_theta = -t.penalty;
      t.directions = -1;
    } else {
      e.ub_theta = bound - t.penalty;
      t.directions = table.num_directions();
    }
    tuples.push_back(t);
    heap.push_back(e);
    return true;
  });
  if (cancelled) return absl::CancelledError("the coarse search was stopped");
  std::make_heap(heap.begin(), heap.end(), LowerPriority);

  // Best first: a tuple is evaluated only if its bound can still change the answer.
  std::vector<Accepted> accepted;
  absl::flat_hash_map<int64_t, size_t> by_key;  // cluster multiset -> index in `accepted`
  double threshold = -std::numeric_limits<double>::infinity();
  auto update_threshold = [&] {
    if (static_cast<int>(accepted.size()) < count) return;
    std::vector<double> thetas;
    for (const Accepted& a : accepted) thetas.push_back(a.theta);
    std::nth_element(thetas.begin(), thetas.begin() + (count - 1), thetas.end(),
                     std::greater<double>());
    threshold = thetas[count - 1];
  };
  std::array<int, kMaxContacts> local{};
  std::array<int, kMaxContacts> labels{};
  int64_t popped = 0;
  int64_t dropped = 0;  // popped and proven by a bound not to change the answer
  while (!heap.empty()) {
    if ((++popped & 4095) == 0 && stop != nullptr && stop->StopRequested()) {
      return absl::CancelledError("the coarse search was stopped");
    }
    Entry top = heap.front();
    if (top.ub_theta < threshold) break;  // nothing left can enter the best `count`
    std::pop_heap(heap.begin(), heap.end(), LowerPriority);
    heap.pop_back();
    Tuple& tuple = tuples[top.order];
    for (int i = 0; i < m; ++i) {
      local[i] = tuple.local[i];
      sorted[i] = faces[local[i]];
      labels[i] = label[local[i]];
    }
    for (int i = 1; i < m; ++i) {  // insertion sort: m <= 8
      for (int j = i; j > 0 && labels[j - 1] > labels[j]; --j) std::swap(labels[j - 1], labels[j]);
    }
    int64_t key = 0;
    for (int i = 0; i < m; ++i) key = key * clusters + labels[i];
    const auto existing = by_key.find(key);
    if (existing != by_key.end() && accepted[existing->second].theta >= top.ub_theta) {
      ++dropped;
      continue;
    }
    if (tuple.directions >= 0 && tuple.directions < table.num_directions()) {
      // Directions were added since this bound was computed: tighten it and requeue, unless
      // it falls below what the tuple must beat, which only rises: then it never enters.
      const double must_beat = existing == by_key.end()
                                   ? threshold
                                   : std::max(threshold, accepted[existing->second].theta);
      const double floor = must_beat + tuple.penalty;
      double bound = table.UpperBoundUnlessBelow(local.data(), m, floor);
      if (bound - tuple.penalty < must_beat ||
          (existing != by_key.end() && accepted[existing->second].theta >= bound - tuple.penalty)) {
        ++dropped;
        continue;
      }
      // Stopped early but kept (the two sides round differently): the whole bound is needed.
      if (bound < floor) bound = table.UpperBound(local.data(), m);
      if (bound <= kForceClosureMargin) {
        top.ub_theta = -tuple.penalty;
        tuple.directions = -1;
      } else {
        top.ub_theta = bound - tuple.penalty;
        tuple.directions = table.num_directions();
      }
      heap.push_back(top);
      std::push_heap(heap.begin(), heap.end(), LowerPriority);
      continue;
    }
    ObjectiveValue value;
    if (tuple.directions < 0) {
      value = ObjectiveValue{-tuple.penalty, 0.0, objective.SortedReachability(sorted_span), false};
      objective.NoteSettled(sorted_span, value);
      ++objective.mutable_counters().bounded;
    } else {
      const int64_t before = objective.counters().full_evaluations;
      value = objective.Evaluate(sorted_span);
      const Vec6& witness = objective.last_witness();
      if (objective.counters().full_evaluations != before &&
          std::abs(witness.squaredNorm() - 1.0) < 1e-6) {
        table.AddDirection(witness, objective);
      }
    }
    Accepted candidate{value.theta, top.order, GraspFaces(sorted.begin(), sorted.begin() + m)};
    if (existing == by_key.end()) {
      by_key.emplace(key, accepted.size());
      accepted.push_back(std::move(candidate));
      update_threshold();
    } else if (Before(candidate, accepted[existing->second])) {
      accepted[existing->second] = std::move(candidate);
      update_threshold();
    }
  }
  objective.mutable_counters().bounded += static_cast<int64_t>(heap.size()) + dropped;
  std::sort(accepted.begin(), accepted.end(), Before);
  if (static_cast<int>(accepted.size()) > count) accepted.resize(count);
  std::vector<GraspFaces> out;
  for (Accepted& a : accepted) out.push_back(std::move(a.faces));
  return out;
}

}  // namespace

absl::StatusOr<std::vector<GraspFaces>> BestCoarseGrasps(const HierarchyLevel& level,
                                                         LevelObjective& objective, uint64_t seed,
                                                         int count, int64_t max_tuples,
                                                         const StopToken* stop,
                                                         double max_pair_distance) {
  const int m = objective.params().contacts;
  std::vector<int32_t> faces;
  std::vector<Vec6> keys;
  UsableFacesAndKeys(level, &faces, &keys);
  const int n = static_cast<int>(faces.size());
  if (count < 1 || n < std::max(6, m)) return std::vector<GraspFaces>{};
  if (std::isinf(max_pair_distance) && BinomialUpTo(n, m, max_tuples) > max_tuples) {
    return std::vector<GraspFaces>{};  // known without listing neighbours
  }
  const LaterNeighbours later = FindLaterNeighbours(level.contacts, faces, max_pair_distance);
  const int64_t num_tuples = CountTuplesUpTo(later, m, max_tuples);
  if (num_tuples > max_tuples) return std::vector<GraspFaces>{};
  return SearchTuples(objective, seed, count, faces, keys, later, num_tuples, stop);
}

double MaxReachablePairDistance(const SolverParameters& params) {
  // Two contacts are at most |p_i - psi| + |p_j - psi| <= sum_k |p_k - psi| = m R apart.
  return params.contacts * params.reach_bound;
}

absl::StatusOr<CoarseStartsResult> CoarseStarts(const MeshHierarchy& hierarchy,
                                                const SolverParameters& params, uint64_t seed,
                                                int count, const StopToken* stop,
                                                int64_t max_finer_tuples) {
  const int m = params.contacts;
  const double max_distance = MaxReachablePairDistance(params);
  // From the top down, the finest level whose tuples that may be reachable are few enough.
  int chosen = -1;
  std::vector<int32_t> faces;
  std::vector<Vec6> keys;
  LaterNeighbours later;
  int64_t num_tuples = 0;
  for (int l = hierarchy.num_levels() - 1; l >= 0; --l) {
    if (stop != nullptr && stop->StopRequested()) {
      return absl::CancelledError("the coarse search was stopped");
    }
    const HierarchyLevel& level = hierarchy.level(l);
    if (level.contacts.num_usable() > kMaxCoarsePairScanFaces) break;
    std::vector<int32_t> level_faces;
    std::vector<Vec6> level_keys;
    UsableFacesAndKeys(level, &level_faces, &level_keys);
    if (static_cast<int>(level_faces.size()) < std::max(6, m)) break;
    LaterNeighbours level_later = FindLaterNeighbours(level.contacts, level_faces, max_distance);
    const int64_t limit =
        chosen < 0 ? kMaxCoarseTuples : std::min(kMaxCoarseTuples, max_finer_tuples);
    const int64_t level_tuples = CountTuplesUpTo(level_later, m, limit);
    if (level_tuples > limit || level_tuples == 0) break;
    chosen = l;
    faces = std::move(level_faces);
    keys = std::move(level_keys);
    later = std::move(level_later);
    num_tuples = level_tuples;
  }
  const HierarchyLevel& top = hierarchy.level(hierarchy.num_levels() - 1);
  if (chosen < 0) {
    return absl::FailedPreconditionError(absl::StrCat(
        "coarse initialisation searches every ", m, "-tuple of the top level's ",
        top.contacts.num_usable(), " usable faces that may be reachable (pairwise within m r = ",
        max_distance, "), which is more than ", kMaxCoarseTuples,
        " (or fewer faces than clusters); use init random or kmeans, fewer contacts, a smaller "
        "r or fewer top_faces"));
  }
  if (chosen == hierarchy.num_levels() - 1 &&
      BinomialUpTo(static_cast<int>(faces.size()), m, kMaxCoarseTuples) <= kMaxCoarseTuples) {
    // The top level is searched whole where it can be: grasps a little beyond r (which Eq. 2
    // scores with a soft penalty) are good starts too, and climb into reach.
    later = FindLaterNeighbours(top.contacts, faces, std::numeric_limits<double>::infinity());
    num_tuples = BinomialUpTo(static_cast<int>(faces.size()), m, kMaxCoarseTuples);
  }
  QualityEvaluator evaluator;
  LevelObjective objective(hierarchy.level(chosen).contacts, params, &evaluator);
  CoarseStartsResult result;
  result.level = chosen;
  ASSIGN_OR_RETURN(result.grasps,
                   SearchTuples(objective, seed, count, faces, keys, later, num_tuples, stop));
  result.counters = objective.counters();
  return result;
}

}  // namespace graspd
