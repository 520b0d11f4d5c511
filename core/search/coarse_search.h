// Exhaustive search of the coarsest level for diverse starts: the k-means heuristic of Sec. V-F
// made exact. The top level has ~100 faces, so every m-tuple of them can be bounded or
// evaluated (C(100, 3) = 161,700 for m = 3), and the best grasp of each combination of k-means
// clusters is the best start that combination can give.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/stop_token.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/search/hill_climbing.h"
#include "core/search/level_objective.h"
#include "core/search/solver_parameters.h"

namespace graspd {

// Searches larger levels (more m-tuples than this) not at all.
inline constexpr int64_t kMaxCoarseTuples = 500'000;

// The `count` best grasps of `level` by theta such that no two have the same multiset of k-means
// clusters (max(6, m) clusters of the faces' own-normalised (midpoint, normal), as KMeansStarts),
// best first, ties to the lexicographically first tuple. Exact: every m-tuple of distinct usable
// faces is evaluated or proven (by a support-function bound) not to change the answer. Empty if
// the level has more than `max_tuples` m-tuples or fewer usable faces than clusters. Cancelled
// once `stop` fires (polled every 4,096 tuples). `objective` must be on `level`; its counters
// say what the search cost.
absl::StatusOr<std::vector<GraspFaces>> BestCoarseGrasps(const HierarchyLevel& level,
                                                         LevelObjective& objective, uint64_t seed,
                                                         int count,
                                                         int64_t max_tuples = kMaxCoarseTuples,
                                                         const StopToken* stop = nullptr);

// Top-level starts taken from BestCoarseGrasps (InitMethod::kCoarseBest, and budget planning
// before its random starts).
inline constexpr int kCoarseStarts = 8;

// BestCoarseGrasps(top level, count) with a fresh objective. FailedPrecondition, saying what to
// use instead, when the top level has too many m-tuples to search (or too few faces); the stop
// token's Cancelled.
absl::StatusOr<std::vector<GraspFaces>> CoarseStarts(const MeshHierarchy& hierarchy,
                                                     const SolverParameters& params, uint64_t seed,
                                                     int count, const StopToken* stop = nullptr);

}  // namespace graspd
