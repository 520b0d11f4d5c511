// Exhaustive search of a coarse level for diverse starts: the k-means heuristic of Sec. V-F
// made exact. The top level has ~100 faces, so every m-tuple of them can be bounded or
// evaluated (C(100, 3) = 161,700 for m = 3), and the best grasp of each combination of k-means
// clusters is the best start that combination can give. A reachable grasp's contacts are
// pairwise within m r, so at a small r only few tuples of a finer level qualify: there the
// search runs on the finest level it can afford, which sees detail the top level has lost
// (fandisk, r = 0.133: a level of 336 faces; a 1 s budget's median Q 0.0601, was 0.0537).
#pragma once

#include <cstdint>
#include <limits>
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
// CoarseStarts lists a level's pairs of faces only up to this many faces (n^2 / 2 distances).
inline constexpr int kMaxCoarsePairScanFaces = 5'000;

// The `count` best grasps of `level` by theta such that no two have the same multiset of k-means
// clusters (max(6, m) clusters of the faces' own-normalised (midpoint, normal), as KMeansStarts),
// best first, ties to the lexicographically first tuple, among the m-tuples of distinct usable
// faces whose midpoints are pairwise at most `max_pair_distance` apart (every tuple by
// default). Exact: every such tuple is evaluated or proven (by a support-function bound) not to
// change the answer. Empty if there are more than `max_tuples` such tuples or fewer usable faces
// than clusters. Cancelled once `stop` fires (polled every 4,096 tuples). `objective` must be on
// `level`; its counters say what the search cost.
absl::StatusOr<std::vector<GraspFaces>> BestCoarseGrasps(
    const HierarchyLevel& level, LevelObjective& objective, uint64_t seed, int count,
    int64_t max_tuples = kMaxCoarseTuples, const StopToken* stop = nullptr,
    double max_pair_distance = std::numeric_limits<double>::infinity());

// m r: no two contacts of a grasp with R <= r are farther apart (R is their mean distance from
// the centroid), so tuples beyond it need not be searched for reachable grasps.
double MaxReachablePairDistance(const SolverParameters& params);

// Starts taken from BestCoarseGrasps (InitMethod::kCoarseBest, and budget planning before its
// random starts).
inline constexpr int kCoarseStarts = 8;

struct CoarseStartsResult {
  int level = 0;                   // the level searched; the grasps are its faces
  std::vector<GraspFaces> grasps;  // best first
  EvaluationCounters counters;     // what the search cost
};

// BestCoarseGrasps on the finest level that has at most kMaxCoarseTuples m-tuples that may be
// reachable (MaxReachablePairDistance), going down from the top level; every tuple of the top
// level is searched where there are at most kMaxCoarseTuples, else those that may be reachable,
// and of a finer level those that may be reachable. On the top level when r is large, several
// levels further down when r is small (few faces of a finer level lie within reach of each other),
// where the search sees the object's detail. Runs from these grasps start on that level.
// FailedPrecondition, saying what to use instead, when even the top level has too many tuples (or
// too few faces); the stop token's Cancelled. Below the top level the search goes only while a
// level has at most `max_finer_tuples` of them (a budget makes it smaller: the search must leave
// time for runs).
absl::StatusOr<CoarseStartsResult> CoarseStarts(const MeshHierarchy& hierarchy,
                                                const SolverParameters& params, uint64_t seed,
                                                int count, const StopToken* stop = nullptr,
                                                int64_t max_finer_tuples = kMaxCoarseTuples);

}  // namespace graspd
