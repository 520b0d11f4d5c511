// Initial grasps for the top level (Alg. 1, "initialize"): random (Sec. IV-A), the k-means
// heuristic of Sec. V-F, or faces the caller chose on the input mesh.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/stop_token.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/search/hill_climbing.h"
#include "core/search/level_objective.h"
#include "core/search/seeded_random.h"

namespace graspd {

// The usable faces of `level` (ascending) and their k-means / matching keys (own-normalised
// midpoint, normal), parallel.
void UsableFacesAndKeys(const HierarchyLevel& level, std::vector<int32_t>* faces,
                        std::vector<Vec6>* keys);

// m distinct usable faces of `surface`, uniformly. FailedPrecondition if it has fewer than m.
absl::StatusOr<GraspFaces> RandomGrasp(const ContactSurface& surface, int m, SeededRandom& random);

// The k-means heuristic of Sec. V-F on level `level` (the paper: the top level): cluster the
// usable faces' (own-normalised midpoint, normal) into max(6, m) clusters and, for every
// combination of m clusters, keep the grasp with one face per cluster of highest theta
// (C(6, 3) = 20 starts for m = 3). Combinations whose product exceeds `max_grasps_per_combination`
// are searched on that many seeded random picks instead. `objective` must be on `level`.
// Up to C(8, 4) x max_grasps_per_combination evaluations (seconds to minutes for m = 4..5):
// `stop` (optional) is polled every 256 candidates, and once it fires the call returns
// Cancelled (a Plan's deadline or cancellation must stop the initialisation too; issue 6).
constexpr int64_t kKMeansMaxGraspsPerCombination = 200'000;
absl::StatusOr<std::vector<GraspFaces>> KMeansStarts(
    const HierarchyLevel& level, LevelObjective& objective, uint64_t seed,
    int64_t max_grasps_per_combination = kKMeansMaxGraspsPerCombination,
    const StopToken* stop = nullptr);

// Carries a grasp given on level `from` up to level `to` > from by matching each face to the
// most similar face of the next coarser level (the inverse direction of Eq. 5); contacts that
// would collide take the next most similar free face. InvalidArgument for a face index out of
// range, a repeated face, or a degenerate face.
absl::StatusOr<GraspFaces> LiftGrasp(const MeshHierarchy& hierarchy, const GraspFaces& faces,
                                     int from, int to);

// The caller's initial faces (of level 0, one per contact) lifted to the top level.
// InvalidArgument for the wrong number of faces or any error of LiftGrasp.
absl::StatusOr<GraspFaces> GivenInitialGrasp(const MeshHierarchy& hierarchy, int contacts,
                                             const GraspFaces& faces);

// Eq. 5 for a whole grasp: each face of level `fine + 1` to the matching face of level `fine`,
// resolving collisions between contacts like LiftGrasp.
GraspFaces ExtendGrasp(const MeshHierarchy& hierarchy, const GraspFaces& coarse, int fine);

}  // namespace graspd
