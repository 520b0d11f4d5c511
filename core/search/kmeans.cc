#include "core/search/kmeans.h"

#include <algorithm>
#include <limits>

#include "core/search/seeded_random.h"

namespace graspd {

std::vector<int> KMeansClusters(const std::vector<Vec6>& points, int clusters, uint64_t seed,
                                int max_iterations) {
  const int n = static_cast<int>(points.size());
  clusters = std::min(clusters, n);
  SeededRandom random(seed);

  // k-means++: each next centre is drawn with probability proportional to D(x)^2.
  std::vector<Vec6> centres;
  centres.push_back(points[random.UniformIndex(n)]);
  std::vector<double> d2(n, std::numeric_limits<double>::infinity());
  while (static_cast<int>(centres.size()) < clusters) {
    double total = 0;
    for (int i = 0; i < n; ++i) {
      d2[i] = std::min(d2[i], (points[i] - centres.back()).squaredNorm());
      total += d2[i];
    }
    int chosen = 0;
    if (total > 0) {
      double target = random.UniformUnit() * total;
      for (chosen = 0; chosen < n - 1; ++chosen) {
        target -= d2[chosen];
        if (target < 0 && d2[chosen] > 0) break;
      }
    }
    centres.push_back(points[chosen]);
  }

  std::vector<int> label(n, -1);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (int c = 0; c < clusters; ++c) {
        const double d = (points[i] - centres[c]).squaredNorm();
        if (d < best_d) best_d = d, best = c;
      }
      if (label[i] != best) label[i] = best, changed = true;
    }
    std::vector<Vec6> sum(clusters, Vec6::Zero());
    std::vector<int> count(clusters, 0);
    for (int i = 0; i < n; ++i) sum[label[i]] += points[i], ++count[label[i]];
    for (int c = 0; c < clusters; ++c) {
      if (count[c] > 0) {
        centres[c] = sum[c] / count[c];
        continue;
      }
      // An empty cluster takes the point farthest from its centre.
      int far = 0;
      double far_d = -1;
      for (int i = 0; i < n; ++i) {
        const double d = (points[i] - centres[label[i]]).squaredNorm();
        if (count[label[i]] > 1 && d > far_d) far_d = d, far = i;
      }
      --count[label[far]];
      label[far] = c;
      count[c] = 1;
      centres[c] = points[far];
      changed = true;
    }
    if (!changed) break;
  }
  return label;
}

}  // namespace graspd
