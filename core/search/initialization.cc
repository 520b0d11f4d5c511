#include "core/search/initialization.h"

#include <algorithm>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/search/kmeans.h"
#include "core/search/support_table.h"

namespace graspd {
namespace {

// Moves every face of `grasp` (on `from`) to its best match on `to`, one step apart. A contact
// whose match is already taken gets the free usable face of `to` nearest its 6-D key: a rare
// case (two contacts on one coarse face), so a linear scan is fine.
GraspFaces MatchGrasp(const HierarchyLevel& from, const HierarchyLevel& to,
                      const GraspFaces& grasp) {
  GraspFaces out;
  for (int32_t f : grasp) {
    const Vec6 key = MatchingKey(from.contacts, from.matching_frame, f);
    int32_t match = to.matcher.Nearest(key);
    if (std::find(out.begin(), out.end(), match) != out.end()) {
      double best = std::numeric_limits<double>::infinity();
      for (int32_t g = 0; g < to.contacts.num_faces(); ++g) {
        if (!to.contacts.usable(g) || std::find(out.begin(), out.end(), g) != out.end()) continue;
        const double d = (MatchingKey(to.contacts, to.matching_frame, g) - key).squaredNorm();
        if (d < best) best = d, match = g;
      }
    }
    out.push_back(match);
  }
  return out;
}

}  // namespace

void UsableFacesAndKeys(const HierarchyLevel& level, std::vector<int32_t>* faces,
                        std::vector<Vec6>* keys) {
  const ContactSurface& surface = level.contacts;
  for (int32_t f = 0; f < surface.num_faces(); ++f) {
    if (!surface.usable(f)) continue;
    faces->push_back(f);
    keys->push_back(MatchingKey(surface, level.matching_frame, f));
  }
}

absl::StatusOr<GraspFaces> RandomGrasp(const ContactSurface& surface, int m, SeededRandom& random) {
  if (surface.num_usable() < m) {
    return absl::FailedPreconditionError(
        absl::StrCat("the mesh level has ", surface.num_usable(), " usable faces, fewer than the ",
                     m, " contacts asked for; use fewer contacts or fewer coarsening steps."));
  }
  GraspFaces grasp;
  while (static_cast<int>(grasp.size()) < m) {
    const auto f = static_cast<int32_t>(random.UniformIndex(surface.num_faces()));
    if (!surface.usable(f) || std::find(grasp.begin(), grasp.end(), f) != grasp.end()) continue;
    grasp.push_back(f);
  }
  return grasp;
}

absl::StatusOr<std::vector<GraspFaces>> KMeansStarts(const HierarchyLevel& level,
                                                     LevelObjective& objective, uint64_t seed,
                                                     int64_t max_grasps_per_combination,
                                                     const StopToken* stop) {
  const int m = objective.params().contacts;
  const int clusters = std::max(6, m);
  std::vector<int32_t> faces;
  std::vector<Vec6> keys;
  UsableFacesAndKeys(level, &faces, &keys);
  if (static_cast<int>(faces.size()) < clusters) {
    return absl::FailedPreconditionError(
        absl::StrCat("k-means initialisation needs at least ", clusters,
                     " usable faces on the top level; it has ", faces.size(),
                     ". Use random initialisation or fewer coarsening steps."));
  }
  const std::vector<int> label = KMeansClusters(keys, clusters, seed);
  std::vector<std::vector<int32_t>> members(clusters);
  for (size_t i = 0; i < faces.size(); ++i) members[label[i]].push_back(faces[i]);

  SupportTable table;
  table.Reset(faces);
  SeededRandom random(seed ^ 0x5EEDull);
  std::vector<GraspFaces> starts;
  std::vector<bool> chosen(clusters, false);
  std::fill(chosen.begin(), chosen.begin() + m, true);
  do {  // every combination of m clusters, in lexicographic order
    std::vector<int> combo;
    for (int c = 0; c < clusters; ++c) {
      if (chosen[c]) combo.push_back(c);
    }
    int64_t product = 1;
    for (int c : combo) product = std::min<int64_t>(product * members[c].size(), INT64_MAX / 64);
    const bool sample = product > max_grasps_per_combination;
    const int64_t count = sample ? max_grasps_per_combination : product;

    GraspFaces best;
    ObjectiveValue best_value{-std::numeric_limits<double>::infinity(), 0, 0, false};
    std::array<int32_t, kMaxContacts> candidate{}, sorted{};
    std::array<int, kMaxContacts> local{};
    for (int64_t index = 0; index < count; ++index) {
      if (stop != nullptr && index % 256 == 0 && stop->StopRequested()) {
        return absl::CancelledError(
            "the k-means initialisation was stopped (cancelled or past the deadline)");
      }
      int64_t rest = index;
      for (int i = 0; i < m; ++i) {
        const auto& pool = members[combo[i]];
        const size_t pick = sample ? random.UniformIndex(pool.size()) : rest % pool.size();
        rest /= static_cast<int64_t>(pool.size());
        candidate[i] = pool[pick];
        local[i] = table.LocalIndex(candidate[i]);
      }
      SortDistinct(absl::MakeConstSpan(candidate.data(), m), &sorted);
      ObjectiveValue value;
      const int64_t before = objective.counters().full_evaluations;
      if (!objective.EvaluateIfAbove(absl::MakeConstSpan(sorted.data(), m),
                                     table.UpperBound(local.data(), m), best_value.theta, &value)) {
        continue;
      }
      if (objective.counters().full_evaluations != before) {
        table.AddDirection(objective.last_witness(), objective);
      }
      if (value.theta > best_value.theta) {
        best_value = value;
        best.assign(candidate.begin(), candidate.begin() + m);
      }
    }
    starts.push_back(best);
  } while (std::prev_permutation(chosen.begin(), chosen.end()));
  return starts;
}

absl::StatusOr<GraspFaces> LiftGrasp(const MeshHierarchy& hierarchy, const GraspFaces& faces,
                                     int from, int to) {
  const ContactSurface& surface = hierarchy.level(from).contacts;
  for (size_t i = 0; i < faces.size(); ++i) {
    const int32_t f = faces[i];
    if (f < 0 || f >= surface.num_faces()) {
      return absl::InvalidArgumentError(absl::StrCat("initial face ", f, " (contact ", i,
                                                     ") is out of range: the mesh has ",
                                                     surface.num_faces(), " faces, 0-based."));
    }
    if (!surface.usable(f)) {
      return absl::InvalidArgumentError(absl::StrCat("initial face ", f, " (contact ", i,
                                                     ") has zero area and cannot be a contact."));
    }
    if (std::count(faces.begin(), faces.end(), f) > 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("initial face ", f, " is given twice; a grasp uses each face once."));
    }
  }
  GraspFaces grasp = faces;
  for (int l = from; l < to; ++l)
    grasp = MatchGrasp(hierarchy.level(l), hierarchy.level(l + 1), grasp);
  return grasp;
}

absl::StatusOr<GraspFaces> GivenInitialGrasp(const MeshHierarchy& hierarchy, int contacts,
                                             const GraspFaces& faces) {
  if (static_cast<int>(faces.size()) != contacts) {
    return absl::InvalidArgumentError(
        absl::StrCat("initial_faces has ", faces.size(), " faces but contacts = ", contacts,
                     "; give one face of the input mesh per contact."));
  }
  return LiftGrasp(hierarchy, faces, 0, hierarchy.num_levels() - 1);
}

GraspFaces ExtendGrasp(const MeshHierarchy& hierarchy, const GraspFaces& coarse, int fine) {
  return MatchGrasp(hierarchy.level(fine + 1), hierarchy.level(fine), coarse);
}

}  // namespace graspd
