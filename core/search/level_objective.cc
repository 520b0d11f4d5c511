#include "core/search/level_objective.h"

#include <algorithm>
#include <cmath>

#include "core/quality/objective.h"

namespace graspd {

bool SortDistinct(absl::Span<const int32_t> faces, std::array<int32_t, kMaxContacts>* out) {
  const size_t m = faces.size();
  for (size_t i = 0; i < m; ++i) {  // insertion sort: m <= 8
    int32_t f = faces[i];
    size_t j = i;
    while (j > 0 && (*out)[j - 1] > f) {
      (*out)[j] = (*out)[j - 1];
      --j;
    }
    (*out)[j] = f;
  }
  for (size_t i = 1; i < m; ++i) {
    if ((*out)[i] == (*out)[i - 1]) return false;
  }
  return true;
}

LevelObjective::LevelObjective(const ContactSurface& surface, const SolverParameters& params,
                               QualityEvaluator* evaluator)
    : surface_(surface),
      params_(params),
      evaluator_(evaluator),
      wrenches_per_contact_(static_cast<size_t>(WrenchesPerContact(params.friction))),
      wrench_slot_(surface.num_faces(), -1) {
  gathered_.reserve(kMaxContacts * wrenches_per_contact_);
}

absl::Span<const Vec6> LevelObjective::FaceWrenches(int32_t face) {
  const size_t k = wrenches_per_contact_;
  int32_t& slot = wrench_slot_[face];
  if (slot < 0) {
    slot = static_cast<int32_t>(wrench_pool_.size() / k);
    AppendContactWrenches(surface_.midpoint(face), surface_.inward_normal(face), params_.friction,
                          &wrench_pool_);
  }
  return absl::MakeConstSpan(wrench_pool_.data() + static_cast<size_t>(slot) * k, k);
}

double LevelObjective::SortedReachability(absl::Span<const int32_t> sorted_faces) const {
  std::array<Vec3, kMaxContacts> contacts;
  for (size_t i = 0; i < sorted_faces.size(); ++i) contacts[i] = surface_.midpoint(sorted_faces[i]);
  return Reachability(absl::MakeConstSpan(contacts.data(), sorted_faces.size()));
}

double LevelObjective::Penalty(double reachability) const {
  return ReachabilityPenalty(reachability, params_.reach_bound, params_.alpha);
}

LevelObjective::Key LevelObjective::MakeKey(absl::Span<const int32_t> sorted_faces) const {
  Key key;
  key.faces.fill(-1);
  std::copy(sorted_faces.begin(), sorted_faces.end(), key.faces.begin());
  return key;
}

ObjectiveValue LevelObjective::ComputeExact(absl::Span<const int32_t> sorted_faces) {
  gathered_.clear();
  for (int32_t f : sorted_faces) {
    absl::Span<const Vec6> w = FaceWrenches(f);
    gathered_.insert(gathered_.end(), w.begin(), w.end());
  }
  const QualityResult q = evaluator_->Evaluate(gathered_);
  ++counters_.full_evaluations;
  last_witness_ = q.witness;
  ObjectiveValue v;
  v.q = q.q;
  v.force_closed = q.force_closed;
  v.reachability = SortedReachability(sorted_faces);
  v.theta = v.q - Penalty(v.reachability);
  NoteSettled(sorted_faces, v);
  return v;
}

void LevelObjective::NoteSettled(absl::Span<const int32_t> sorted_faces,
                                 const ObjectiveValue& value) {
  if (!IsReachable(value.reachability, params_)) return;
  if (best_reachable_.has_value() && !(value.theta > best_reachable_->value.theta)) return;
  BestReachable best;
  std::copy(sorted_faces.begin(), sorted_faces.end(), best.faces.begin());
  best.size = static_cast<int>(sorted_faces.size());
  best.value = value;
  best_reachable_ = best;
}

ObjectiveValue LevelObjective::Evaluate(absl::Span<const int32_t> faces) {
  std::array<int32_t, kMaxContacts> sorted;
  SortDistinct(faces, &sorted);
  const absl::Span<const int32_t> s(sorted.data(), faces.size());
  const Key key = MakeKey(s);
  if (auto it = table_.find(key); it != table_.end()) {
    ++counters_.lut_hits;
    return it->second;
  }
  const ObjectiveValue v = ComputeExact(s);
  table_.emplace(key, v);
  return v;
}

bool LevelObjective::EvaluateIfAbove(absl::Span<const int32_t> sorted_faces, double upper_bound_q,
                                     double threshold, ObjectiveValue* value) {
  const double reachability = SortedReachability(sorted_faces);
  const double penalty = Penalty(reachability);
  if (upper_bound_q <= kForceClosureMargin) {
    // Certainly not force-closed: Q is exactly 0 and theta needs no hull.
    ++counters_.bounded;
    *value = ObjectiveValue{-penalty, 0.0, reachability, false};
    NoteSettled(sorted_faces, *value);
    return true;
  }
  if (upper_bound_q - penalty <= threshold) {
    ++counters_.bounded;
    return false;
  }
  const Key key = MakeKey(sorted_faces);
  if (auto it = table_.find(key); it != table_.end()) {
    ++counters_.lut_hits;
    *value = it->second;
    return true;
  }
  *value = ComputeExact(sorted_faces);
  table_.emplace(key, *value);
  return true;
}

}  // namespace graspd
