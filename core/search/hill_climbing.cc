#include "core/search/hill_climbing.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/search/support_table.h"

namespace graspd {
namespace {

constexpr int kMaxDirections = SupportTable::kMaxDirections;
// Candidates bounded and ordered at a time (24 bytes each).
constexpr int64_t kChunk = 1 << 20;

struct Candidate {
  double ub_theta;  // upper bound on theta
  double penalty;   // the reachability penalty (exact)
  int64_t index;    // position in the neighbourhood product, in enumeration order
  int directions;   // bound directions the bound was computed with
};

}  // namespace

absl::StatusOr<HillClimbResult> HillClimb(LevelObjective& objective, const GraspFaces& start,
                                          const StopToken* stop) {
  const SolverParameters& params = objective.params();
  const ContactSurface& surface = objective.surface();
  const int m = static_cast<int>(start.size());

  HillClimbResult result;
  result.grasp = start;
  result.value = objective.Evaluate(start);
  result.path.push_back(start);
  result.path_theta.push_back(result.value.theta);

  // Witness directions of full evaluations, newest last. Any unit direction gives a valid
  // bound; a flat hull's zero witness gives none and is left out.
  std::vector<Vec6> recent_witnesses;
  auto is_unit = [](const Vec6& u) { return std::abs(u.squaredNorm() - 1.0) < 1e-6; };
  if (is_unit(objective.last_witness())) recent_witnesses.push_back(objective.last_witness());
  std::vector<std::vector<int32_t>> hoods(m);
  std::vector<int32_t> union_faces;
  SupportTable table;

  while (result.steps < params.max_steps_per_level) {
    if (stop != nullptr && stop->StopRequested()) {
      result.stopped = true;
      return result;
    }
    ++result.steps;
    const int eta =
        params.adaptive && !result.value.force_closed ? std::max(params.eta, 2) : params.eta;
    int64_t product = 1;
    union_faces.clear();
    for (int i = 0; i < m; ++i) {
      hoods[i] = surface.Neighbourhood(result.grasp[i], eta);
      product *= static_cast<int64_t>(hoods[i].size());
      if (product > params.max_candidates_per_step) {
        return absl::ResourceExhaustedError(absl::StrCat(
            "a hill-climbing step would have to compare more than ", params.max_candidates_per_step,
            " grasps (", m, " contacts, neighbourhood order ", eta,
            "); use fewer contacts, a lower eta, adaptive off, or raise max_candidates_per_step."));
      }
      union_faces.insert(union_faces.end(), hoods[i].begin(), hoods[i].end());
    }
    std::sort(union_faces.begin(), union_faces.end());
    union_faces.erase(std::unique(union_faces.begin(), union_faces.end()), union_faces.end());
    table.Reset(union_faces);
    for (auto it = recent_witnesses.rbegin(); it != recent_witnesses.rend() && !table.full();
         ++it) {
      table.AddDirection(*it, objective);
    }
    std::vector<std::vector<int>> hood_local(m);
    for (int i = 0; i < m; ++i) {
      for (int32_t f : hoods[i]) hood_local[i].push_back(table.LocalIndex(f));
    }

    // Best-first scan of the product (branch and bound): every candidate gets a cheap upper
    // bound on theta; candidates are then taken in decreasing bound order and evaluated
    // exactly until the best exact theta beats every remaining bound. Ties go to the lowest
    // enumeration index, and the current grasp (index -1) wins every tie, so the result is
    // exactly that of evaluating the product in order and keeping the first strict maximum.
    // The product is processed in chunks so memory stays bounded for huge neighbourhoods.
    std::array<int64_t, kMaxContacts> stride{};
    stride[m - 1] = 1;
    for (int i = m - 2; i >= 0; --i)
      stride[i] = stride[i + 1] * static_cast<int64_t>(hoods[i + 1].size());
    int64_t best_index = -1;
    ObjectiveValue best_value = result.value;
    std::array<int32_t, kMaxContacts> candidate{};
    std::array<int32_t, kMaxContacts> sorted{};
    std::array<int, kMaxContacts> local{};
    auto decode = [&](int64_t index) {
      for (int i = 0; i < m; ++i) {
        const int p = static_cast<int>(index / stride[i] % static_cast<int64_t>(hoods[i].size()));
        candidate[i] = hoods[i][p];
        local[i] = hood_local[i][p];
      }
      return SortDistinct(absl::MakeConstSpan(candidate.data(), m), &sorted);
    };
    auto offer = [&](const ObjectiveValue& value, int64_t index) {
      if (value.theta > best_value.theta ||
          (value.theta == best_value.theta && index < best_index)) {
        best_value = value;
        best_index = index;
      }
    };
    // Heap order: larger bound first, then lower index.
    auto lower_priority = [](const Candidate& a, const Candidate& b) {
      return a.ub_theta < b.ub_theta || (a.ub_theta == b.ub_theta && a.index > b.index);
    };
    const auto sorted_span = absl::MakeConstSpan(sorted.data(), m);
    std::vector<Candidate> heap;
    for (int64_t chunk = 0; chunk < product; chunk += kChunk) {
      if (stop != nullptr && stop->StopRequested()) {
        result.stopped = true;
        return result;
      }
      heap.clear();
      const int64_t chunk_end = std::min(product, chunk + kChunk);
      for (int64_t index = chunk; index < chunk_end; ++index) {
        if (!decode(index) ||
            std::equal(candidate.begin(), candidate.begin() + m, result.grasp.begin())) {
          continue;
        }
        const double reachability = objective.SortedReachability(sorted_span);
        const double penalty = objective.Penalty(reachability);
        const double bound = table.UpperBound(local.data(), m);
        if (bound <= kForceClosureMargin) {  // certainly not force-closed: theta is exact
          ++objective.mutable_counters().bounded;
          offer(ObjectiveValue{-penalty, 0.0, reachability, false}, index);
          continue;
        }
        if (bound - penalty < best_value.theta) {
          ++objective.mutable_counters().bounded;
          continue;
        }
        heap.push_back({bound - penalty, penalty, index, table.num_directions()});
      }
      std::make_heap(heap.begin(), heap.end(), lower_priority);
      while (!heap.empty()) {
        Candidate top = heap.front();
        if (top.ub_theta < best_value.theta ||
            (top.ub_theta == best_value.theta && top.index > best_index)) {
          break;  // no remaining candidate can win
        }
        std::pop_heap(heap.begin(), heap.end(), lower_priority);
        heap.pop_back();
        decode(top.index);
        const double bound = table.UpperBound(local.data(), m);
        if (top.directions < table.num_directions()) {
          // Directions were added since this bound was computed: tighten it and requeue.
          if (bound <= kForceClosureMargin) {
            ++objective.mutable_counters().bounded;
            offer(
                ObjectiveValue{-top.penalty, 0.0, objective.SortedReachability(sorted_span), false},
                top.index);
            continue;
          }
          top.ub_theta = bound - top.penalty;
          top.directions = table.num_directions();
          heap.push_back(top);
          std::push_heap(heap.begin(), heap.end(), lower_priority);
          continue;
        }
        ObjectiveValue value;
        const int64_t before = objective.counters().full_evaluations;
        objective.EvaluateIfAbove(sorted_span, bound, -std::numeric_limits<double>::infinity(),
                                  &value);
        if (objective.counters().full_evaluations != before && is_unit(objective.last_witness())) {
          // A fresh hull: its witness sharpens the bounds of the rest of the scan.
          table.AddDirection(objective.last_witness(), objective);
          recent_witnesses.push_back(objective.last_witness());
        }
        offer(value, top.index);
      }
      objective.mutable_counters().bounded += static_cast<int64_t>(heap.size());
    }
    GraspFaces best = result.grasp;
    if (best_index >= 0) {
      decode(best_index);
      best.assign(candidate.begin(), candidate.begin() + m);
    }
    if (recent_witnesses.size() > 4 * kMaxDirections) {
      recent_witnesses.erase(recent_witnesses.begin(), recent_witnesses.end() - kMaxDirections);
    }
    if (best == result.grasp) break;  // converged: nothing strictly better
    result.grasp = best;
    result.value = best_value;
    ++result.moves;
    result.path.push_back(best);
    result.path_theta.push_back(best_value.theta);
  }
  return result;
}

}  // namespace graspd
