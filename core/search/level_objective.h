// theta (Eq. 2) of grasps on one level of the hierarchy, with the paper's look-up table of
// evaluated grasps and a cache of each face's cone wrenches. One per solver run and level;
// not thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/types/span.h"
#include "core/common/eigen_types.h"
#include "core/mesh/contact_surface.h"
#include "core/quality/grasp_quality.h"
#include "core/search/solver_parameters.h"
#include "core/search/solver_reports.h"

namespace graspd {

using GraspFacesArray = std::array<int32_t, kMaxContacts>;

struct ObjectiveValue {
  double theta = 0.0;
  double q = 0.0;
  double reachability = 0.0;
  bool force_closed = false;
};

class LevelObjective {
 public:
  // `surface` must outlive this object; contacts live in level 0's normalised frame.
  LevelObjective(const ContactSurface& surface, const SolverParameters& params,
                 QualityEvaluator* evaluator);

  const ContactSurface& surface() const { return surface_; }
  const SolverParameters& params() const { return params_; }

  // Exact theta of a grasp of distinct usable faces (any order: theta is a function of the
  // set, evaluated in sorted order so that permutations agree to the last bit).
  ObjectiveValue Evaluate(absl::Span<const int32_t> faces);

  // Like Evaluate, but may return false without computing Q when `upper_bound_q` (a valid
  // upper bound of Q for this grasp) proves theta <= threshold. On true, *value is exact.
  // `sorted_faces` must be sorted ascending.
  bool EvaluateIfAbove(absl::Span<const int32_t> sorted_faces, double upper_bound_q,
                       double threshold, ObjectiveValue* value);

  // Records a value settled without Evaluate (Q = 0 proven by a bound) for best_reachable().
  void NoteSettled(absl::Span<const int32_t> sorted_faces, const ObjectiveValue& value);

  // The reachable grasp (R <= r) of highest theta among every grasp this objective settled
  // exactly (full evaluations and Q = 0 bounds; the first found wins ties); faces ascending.
  // ReachMode::kStrict returns it when the climb ends on an unreachable grasp.
  struct BestReachable {
    GraspFacesArray faces{};
    int size = 0;
    ObjectiveValue value;
    std::vector<int32_t> Faces() const { return {faces.begin(), faces.begin() + size}; }
  };
  const std::optional<BestReachable>& best_reachable() const { return best_reachable_; }

  // R of a sorted set of faces, and its penalty.
  double SortedReachability(absl::Span<const int32_t> sorted_faces) const;
  double Penalty(double reachability) const;

  // The k cone wrenches of one face, computed once per face.
  absl::Span<const Vec6> FaceWrenches(int32_t face);
  // The witness direction of the last full evaluation (see QualityResult::witness).
  const Vec6& last_witness() const { return last_witness_; }

  const EvaluationCounters& counters() const { return counters_; }
  EvaluationCounters& mutable_counters() { return counters_; }

 private:
  struct Key {
    std::array<int32_t, kMaxContacts> faces{};
    bool operator==(const Key& o) const { return faces == o.faces; }
    template <typename H>
    friend H AbslHashValue(H h, const Key& k) {
      return H::combine_contiguous(std::move(h), k.faces.data(), k.faces.size());
    }
  };
  Key MakeKey(absl::Span<const int32_t> sorted_faces) const;
  ObjectiveValue ComputeExact(absl::Span<const int32_t> sorted_faces);

  const ContactSurface& surface_;
  const SolverParameters& params_;
  QualityEvaluator* evaluator_;
  size_t wrenches_per_contact_;       // WrenchesPerContact(params.friction)
  std::vector<int32_t> wrench_slot_;  // per face: index into wrench_pool_ / wrenches_per_contact_
  std::vector<Vec6> wrench_pool_;
  std::vector<Vec6> gathered_;                      // scratch: the wrenches of one grasp
  absl::flat_hash_map<Key, ObjectiveValue> table_;  // the paper's look-up table
  Vec6 last_witness_ = Vec6::Zero();
  EvaluationCounters counters_;
  std::optional<BestReachable> best_reachable_;
};

// Sorts a small grasp into `out` (ascending); returns false if two faces are equal.
bool SortDistinct(absl::Span<const int32_t> faces, std::array<int32_t, kMaxContacts>* out);

}  // namespace graspd
