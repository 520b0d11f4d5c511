#include "core/search/coarse_search.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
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

struct Tuple {
  double ub_theta;  // upper bound on theta (exact when exact_zero)
  double penalty;
  int64_t order;   // lexicographic rank of the tuple
  int directions;  // bound directions the bound used; -1: Q = 0 is proven, theta is exact
  std::array<int16_t, kMaxContacts> local;
};

// Heap order: larger bound first, then the lexicographically first tuple.
bool LowerPriority(const Tuple& a, const Tuple& b) {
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

}  // namespace

absl::StatusOr<std::vector<GraspFaces>> BestCoarseGrasps(const HierarchyLevel& level,
                                                         LevelObjective& objective, uint64_t seed,
                                                         int count, int64_t max_tuples,
                                                         const StopToken* stop) {
  const int m = objective.params().contacts;
  const int clusters = std::max(6, m);
  std::vector<int32_t> faces;
  std::vector<Vec6> keys;
  UsableFacesAndKeys(level, &faces, &keys);
  const int n = static_cast<int>(faces.size());
  if (count < 1 || n < clusters || BinomialUpTo(n, m, max_tuples) > max_tuples) {
    return std::vector<GraspFaces>{};
  }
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

  // Every m-tuple, lexicographically, with a first bound from the axis directions.
  std::vector<Tuple> heap;
  heap.reserve(static_cast<size_t>(BinomialUpTo(n, m, max_tuples)));
  std::array<int, kMaxContacts> c{};
  for (int i = 0; i < m; ++i) c[i] = i;
  std::array<int32_t, kMaxContacts> sorted{};
  const auto sorted_span = absl::MakeConstSpan(sorted.data(), m);
  for (int64_t order = 0;; ++order) {
    if ((order & 4095) == 0 && stop != nullptr && stop->StopRequested()) {
      return absl::CancelledError("the coarse search was stopped");
    }
    Tuple t;
    t.order = order;
    for (int i = 0; i < m; ++i) {
      sorted[i] = faces[c[i]];
      t.local[i] = static_cast<int16_t>(c[i]);
    }
    t.penalty = objective.Penalty(objective.SortedReachability(sorted_span));
    const double bound = table.UpperBound(c.data(), m);
    if (bound <= kForceClosureMargin) {
      t.ub_theta = -t.penalty;
      t.directions = -1;
    } else {
      t.ub_theta = bound - t.penalty;
      t.directions = table.num_directions();
    }
    heap.push_back(t);
    int i = m - 1;
    while (i >= 0 && c[i] == n - m + i) --i;
    if (i < 0) break;
    ++c[i];
    for (int j = i + 1; j < m; ++j) c[j] = c[j - 1] + 1;
  }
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
  while (!heap.empty()) {
    if ((++popped & 4095) == 0 && stop != nullptr && stop->StopRequested()) {
      return absl::CancelledError("the coarse search was stopped");
    }
    Tuple top = heap.front();
    if (top.ub_theta < threshold) break;  // nothing left can enter the best `count`
    std::pop_heap(heap.begin(), heap.end(), LowerPriority);
    heap.pop_back();
    for (int i = 0; i < m; ++i) {
      local[i] = top.local[i];
      sorted[i] = faces[local[i]];
      labels[i] = label[local[i]];
    }
    for (int i = 1; i < m; ++i) {  // insertion sort: m <= 8
      for (int j = i; j > 0 && labels[j - 1] > labels[j]; --j) std::swap(labels[j - 1], labels[j]);
    }
    int64_t key = 0;
    for (int i = 0; i < m; ++i) key = key * clusters + labels[i];
    const auto existing = by_key.find(key);
    if (existing != by_key.end() && accepted[existing->second].theta >= top.ub_theta) continue;
    if (top.directions >= 0 && top.directions < table.num_directions()) {
      // Directions were added since this bound was computed: tighten it and requeue.
      const double bound = table.UpperBound(local.data(), m);
      if (bound <= kForceClosureMargin) {
        top.ub_theta = -top.penalty;
        top.directions = -1;
      } else {
        top.ub_theta = bound - top.penalty;
        top.directions = table.num_directions();
      }
      heap.push_back(top);
      std::push_heap(heap.begin(), heap.end(), LowerPriority);
      continue;
    }
    ObjectiveValue value;
    if (top.directions < 0) {
      value = ObjectiveValue{-top.penalty, 0.0, objective.SortedReachability(sorted_span), false};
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
  objective.mutable_counters().bounded += static_cast<int64_t>(heap.size());
  std::sort(accepted.begin(), accepted.end(), Before);
  if (static_cast<int>(accepted.size()) > count) accepted.resize(count);
  std::vector<GraspFaces> out;
  for (Accepted& a : accepted) out.push_back(std::move(a.faces));
  return out;
}

absl::StatusOr<std::vector<GraspFaces>> CoarseStarts(const MeshHierarchy& hierarchy,
                                                     const SolverParameters& params, uint64_t seed,
                                                     int count, const StopToken* stop) {
  const HierarchyLevel& top = hierarchy.level(hierarchy.num_levels() - 1);
  QualityEvaluator evaluator;
  LevelObjective objective(top.contacts, params, &evaluator);
  absl::StatusOr<std::vector<GraspFaces>> starts =
      BestCoarseGrasps(top, objective, seed, count, kMaxCoarseTuples, stop);
  if (starts.ok() && starts->empty()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "coarse initialisation searches every ", params.contacts, "-tuple of the top level's ",
        top.contacts.num_usable(), " usable faces, which is more than ", kMaxCoarseTuples,
        " (or fewer faces than clusters); use init random or kmeans, fewer contacts or fewer "
        "top_faces"));
  }
  return starts;
}

}  // namespace graspd
