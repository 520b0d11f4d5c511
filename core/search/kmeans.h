// Lloyd's k-means with k-means++ seeding on 6-D points, deterministic for a given seed.
#pragma once

#include <cstdint>
#include <vector>

#include "core/common/eigen_types.h"

namespace graspd {

// Cluster index (0..clusters-1) of every point. Every cluster gets at least one point when
// points.size() >= clusters. @pre clusters >= 1, points non-empty.
std::vector<int> KMeansClusters(const std::vector<Vec6>& points, int clusters, uint64_t seed,
                                int max_iterations = 100);

}  // namespace graspd
