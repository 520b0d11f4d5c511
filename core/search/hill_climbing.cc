#include "core/search/hill_climbing.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/search/support_table.h"

namespace graspd {
namespace {

constexpr int kMaxDirections = SupportTable::kMaxDirections;
// Candidates bounded and ordered at a time (24 bytes each).
constexpr int64_t kChunk = 1 << 20;
// How often a scan polls its stop token: every this many candidates bounded, and every this
// many exact evaluations (a budget's time limit must end a large scan promptly).
constexpr int64_t kStopPollCandidates = 1 << 15;
constexpr int64_t kStopPollPops = 1 << 6;

// One block of a step's neighbourhood. The full product of Eq. 4 is one block in which every
// contact ranges over its whole neighbourhood (its own face included). Moves of at most K < m
// contacts are one block per set of 1..K contacts that move, each moved contact ranging over
// its neighbourhood without its own face, so every candidate grasp appears exactly once.
struct MoveBlock {
  int64_t offset = 0;  // index of the block's first candidate in the step's enumeration
  int64_t size = 0;
  bool full = false;
  int num_moved = 0;
  std::array<int, kMaxContacts> moved{};       // contact indices, ascending
  std::array<int64_t, kMaxContacts> stride{};  // per moved position; the last is 1
};

// a * b, or `saturation` if that is smaller.
int64_t SaturatingProduct(int64_t a, int64_t b, int64_t saturation) {
  if (b != 0 && a > saturation / b) return saturation;
  return std::min(a * b, saturation);
}

// Appends the block of `moved` (ranging over `choices`) unless it is empty; *total grows by its
// size and saturates just above `cap`.
void AddBlock(const int* moved, int count, bool full,
              const std::vector<std::vector<int32_t>>& choices, int64_t cap, int64_t* total,
              std::vector<MoveBlock>* blocks) {
  MoveBlock block;
  block.full = full;
  block.num_moved = count;
  int64_t size = 1;
  for (int p = count - 1; p >= 0; --p) {
    block.moved[p] = moved[p];
    block.stride[p] = size;
    size = SaturatingProduct(size, static_cast<int64_t>(choices[moved[p]].size()), cap + 1);
  }
  if (size == 0) return;
  block.size = size;
  block.offset = *total;
  *total = std::min(*total + size, cap + 1);
  blocks->push_back(block);
}

// Calls visit(contacts, count) for every set of 1..k of the contacts 0..m-1: smaller sets
// first, each size in lexicographic order.
template <typename Visit>
void ForEachSubset(int m, int k, Visit visit) {
  std::array<int, kMaxContacts> set{};
  for (int size = 1; size <= k; ++size) {
    for (int i = 0; i < size; ++i) set[i] = i;
    while (true) {
      visit(set.data(), size);
      int i = size - 1;
      while (i >= 0 && set[i] == m - size + i) --i;
      if (i < 0) break;
      ++set[i];
      for (int j = i + 1; j < size; ++j) set[j] = set[j - 1] + 1;
    }
  }
}

struct Candidate {
  double ub_theta;  // upper bound on theta
  double penalty;   // the reachability penalty (exact)
  int64_t index;    // position in the neighbourhood product, in enumeration order
  int directions;   // bound directions the bound was computed with
};

}  // namespace

absl::StatusOr<HillClimbResult> HillClimb(LevelObjective& objective, const GraspFaces& start,
                                          const HillClimbOptions& options) {
  const StopToken* stop = options.stop;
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
  std::vector<std::vector<int32_t>> hoods(m);   // N^eta of each contact, its own face included
  std::vector<std::vector<int32_t>> others(m);  // the same without the contact's own face
  std::vector<int32_t> union_faces;
  SupportTable table;
  std::vector<MoveBlock> blocks;
  std::vector<int64_t> block_offsets;

  // 0: the schedule's first neighbourhood, 1: its wider one, 2: its final polish (eta + 1).
  int tier = 0;
  int polish_moves = 0;  // the final polish's contacts, from the schedule that entered tier 2
  while (result.steps < params.max_steps_per_level) {
    if ((stop != nullptr && stop->StopRequested()) ||
        objective.counters().full_evaluations >= options.max_full_evaluations) {
      result.stopped = true;
      return result;
    }
    ++result.steps;
    const int eta =
        (params.adaptive && !result.value.force_closed ? std::max(params.eta, 2) : params.eta) +
        (tier == 2 ? 1 : 0);
    const int64_t cap = params.max_candidates_per_step;
    int64_t full_product = 1;  // saturates just above the larger of the two limits
    const int64_t saturation = std::max(cap, kAutoFullProductLimit) + 1;
    union_faces.clear();
    for (int i = 0; i < m; ++i) {
      hoods[i] = surface.Neighbourhood(result.grasp[i], eta);
      others[i].clear();
      for (int32_t f : hoods[i]) {
        if (f != result.grasp[i]) others[i].push_back(f);
      }
      full_product =
          SaturatingProduct(full_product, static_cast<int64_t>(hoods[i].size()), saturation);
      union_faces.insert(union_faces.end(), hoods[i].begin(), hoods[i].end());
    }
    // step_grasps[k]: grasps that move at most k contacts = 1 + e_1 + ... + e_k, e_s the
    // elementary symmetric sums of the contacts' |N^eta| - 1 (e_s: exactly s move).
    std::array<int64_t, kMaxContacts + 1> exactly{};
    exactly[0] = 1;
    for (int i = 0; i < m; ++i) {
      const auto moves = static_cast<int64_t>(others[i].size());
      for (int s = i + 1; s >= 1; --s) {
        exactly[s] =
            std::min(exactly[s] + SaturatingProduct(exactly[s - 1], moves, saturation), saturation);
      }
    }
    std::array<int64_t, kMaxContacts + 1> step_grasps{};
    step_grasps[0] = 1;
    for (int k = 1; k <= m; ++k) {
      step_grasps[k] = std::min(step_grasps[k - 1] + exactly[k], saturation);
    }
    step_grasps[m] = full_product;  // the same number, computed as the product
    const MoveSchedule schedule =
        MovedContactsPerStep(params, absl::MakeConstSpan(step_grasps.data(), m + 1));
    const int moved_at_most = tier == 0 ? schedule.first : tier == 1 ? schedule.then : polish_moves;
    blocks.clear();
    int64_t total = 0;
    if (moved_at_most >= m) {
      std::array<int, kMaxContacts> all{};
      for (int i = 0; i < m; ++i) all[i] = i;
      AddBlock(all.data(), m, /*full=*/true, hoods, cap, &total, &blocks);
    } else {
      ForEachSubset(m, moved_at_most, [&](const int* moved, int count) {
        AddBlock(moved, count, /*full=*/false, others, cap, &total, &blocks);
      });
    }
    if (total > cap) {
      return absl::InvalidArgumentError(absl::StrCat(
          "a hill-climbing step would have to compare more than ", cap, " grasps (", m,
          " contacts, neighbourhood order ", eta, ", ",
          moved_at_most >= m ? std::string("every contact moving")
                             : absl::StrCat("at most ", moved_at_most, " contacts moving"),
          "); use fewer contacts, a lower eta, adaptive off, a smaller max_moved_contacts, or "
          "raise max_candidates_per_step (at most 10^10)."));
    }
    block_offsets.clear();
    for (const MoveBlock& b : blocks) block_offsets.push_back(b.offset);
    const int64_t product = total;
    std::sort(union_faces.begin(), union_faces.end());
    union_faces.erase(std::unique(union_faces.begin(), union_faces.end()), union_faces.end());
    table.Reset(union_faces);
    for (auto it = recent_witnesses.rbegin(); it != recent_witnesses.rend() && !table.full();
         ++it) {
      table.AddDirection(*it, objective);
    }
    std::vector<std::vector<int>> hood_local(m), other_local(m);
    std::array<int, kMaxContacts> current_local{};
    for (int i = 0; i < m; ++i) {
      for (int32_t f : hoods[i]) hood_local[i].push_back(table.LocalIndex(f));
      for (int32_t f : others[i]) other_local[i].push_back(table.LocalIndex(f));
      current_local[i] = table.LocalIndex(result.grasp[i]);
    }

    // Best-first scan of the product (branch and bound): every candidate gets a cheap upper
    // bound on theta; candidates are then taken in decreasing bound order and evaluated
    // exactly until the best exact theta beats every remaining bound. Ties go to the lowest
    // enumeration index, and the current grasp (index -1) wins every tie, so the result is
    // exactly that of evaluating the product in order and keeping the first strict maximum.
    // The product is processed in chunks so memory stays bounded for huge neighbourhoods.
    int64_t best_index = -1;
    ObjectiveValue best_value = result.value;
    std::array<int32_t, kMaxContacts> candidate{};
    std::array<int32_t, kMaxContacts> sorted{};
    std::array<int, kMaxContacts> local{};
    // Candidate `index` of the step's enumeration: blocks in order, and within a block the
    // moved contacts in mixed radix, the last one fastest (for the full product this is the
    // order of the paper's Cartesian product).
    auto decode = [&](int64_t index) {
      const auto it = std::upper_bound(block_offsets.begin(), block_offsets.end(), index) - 1;
      const MoveBlock& block = blocks[it - block_offsets.begin()];
      const int64_t within = index - block.offset;
      std::copy(result.grasp.begin(), result.grasp.end(), candidate.begin());
      std::copy(current_local.begin(), current_local.begin() + m, local.begin());
      for (int p = 0; p < block.num_moved; ++p) {
        const int c = block.moved[p];
        const std::vector<int32_t>& faces = block.full ? hoods[c] : others[c];
        const std::vector<int>& faces_local = block.full ? hood_local[c] : other_local[c];
        const size_t pos =
            static_cast<size_t>(within / block.stride[p] % static_cast<int64_t>(faces.size()));
        candidate[c] = faces[pos];
        local[c] = faces_local[pos];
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
    // Ends the climb inside a scan (the stop token, or the evaluation cap): a strictly better
    // grasp the scan has already found is taken as a move, since its theta is exact and a
    // best-first scan finds the most promising candidates first; otherwise the grasp stays.
    auto cut_short = [&] {
      if (best_index >= 0) {
        decode(best_index);
        result.grasp.assign(candidate.begin(), candidate.begin() + m);
        result.value = best_value;
        ++result.moves;
        result.path.push_back(result.grasp);
        result.path_theta.push_back(best_value.theta);
      }
      result.stopped = true;
      return std::move(result);
    };
    const auto capped = [&] {
      return objective.counters().full_evaluations >= options.max_full_evaluations;
    };
    // Heap order: larger bound first, then lower index.
    auto lower_priority = [](const Candidate& a, const Candidate& b) {
      return a.ub_theta < b.ub_theta || (a.ub_theta == b.ub_theta && a.index > b.index);
    };
    const auto sorted_span = absl::MakeConstSpan(sorted.data(), m);
    std::vector<Candidate> heap;
    for (int64_t chunk = 0; chunk < product; chunk += kChunk) {
      if (stop != nullptr && stop->StopRequested()) return cut_short();
      heap.clear();
      const int64_t chunk_end = std::min(product, chunk + kChunk);
      for (int64_t index = chunk; index < chunk_end; ++index) {
        if ((index & (kStopPollCandidates - 1)) == 0 && index > chunk && stop != nullptr &&
            stop->StopRequested()) {
          return cut_short();
        }
        if (!decode(index) ||
            std::equal(candidate.begin(), candidate.begin() + m, result.grasp.begin())) {
          continue;
        }
        const double reachability = objective.SortedReachability(sorted_span);
        const double penalty = objective.Penalty(reachability);
        const double bound = table.UpperBound(local.data(), m);
        if (bound <= kForceClosureMargin) {  // certainly not force-closed: theta is exact
          ++objective.mutable_counters().bounded;
          const ObjectiveValue value{-penalty, 0.0, reachability, false};
          objective.NoteSettled(sorted_span, value);
          offer(value, index);
          continue;
        }
        if (bound - penalty < best_value.theta) {
          ++objective.mutable_counters().bounded;
          continue;
        }
        heap.push_back({bound - penalty, penalty, index, table.num_directions()});
      }
      std::make_heap(heap.begin(), heap.end(), lower_priority);
      int64_t pops = 0;
      while (!heap.empty()) {
        if ((++pops & (kStopPollPops - 1)) == 0 && stop != nullptr && stop->StopRequested()) {
          return cut_short();
        }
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
            const ObjectiveValue value{-top.penalty, 0.0, objective.SortedReachability(sorted_span),
                                       false};
            objective.NoteSettled(sorted_span, value);
            offer(value, top.index);
            continue;
          }
          top.ub_theta = bound - top.penalty;
          top.directions = table.num_directions();
          heap.push_back(top);
          std::push_heap(heap.begin(), heap.end(), lower_priority);
          continue;
        }
        if (capped()) return cut_short();  // before the evaluation: the cap is never passed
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
    if (best == result.grasp) {
      // Nothing strictly better among these moves: converged, unless the schedule has a wider
      // neighbourhood to try from here (variable neighbourhood descent).
      if (tier == 0 && schedule.then > schedule.first) {
        tier = 1;
        continue;
      }
      if (tier == 1 && options.final_level && schedule.final_polish > 0) {
        tier = 2;
        polish_moves = schedule.final_polish;
        continue;
      }
      break;
    }
    tier = 0;  // an improvement: back to the cheap moves
    result.grasp = best;
    result.value = best_value;
    ++result.moves;
    result.path.push_back(best);
    result.path_theta.push_back(best_value.theta);
  }
  return result;
}

}  // namespace graspd
