// A counting sort for items keyed by a small integer (a vertex index): linear in the items and
// keys, where std::sort of a mesh's 3F edge uses was 40 % of loading the bunny.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace graspd {

// The items that for_each(emit) emits (it is called twice and must emit the same items both
// times), sorted by key(item), an integer in [0, num_keys), and items of equal key by `less`:
// the order std::sort gives with a comparison on (key, less), in O(n + num_keys) plus sorts of
// the equal-key runs (a vertex's few edges). The items are written once, in place.
template <typename T, typename ForEach, typename Key, typename Less>
std::vector<T> SortedByBoundedKey(int32_t num_keys, ForEach for_each, Key key, Less less) {
  std::vector<int32_t> start(static_cast<size_t>(num_keys) + 1, 0);
  for_each([&](const T& item) { ++start[static_cast<size_t>(key(item)) + 1]; });
  for (int32_t k = 0; k < num_keys; ++k) start[k + 1] += start[k];
  std::vector<T> sorted(static_cast<size_t>(start[num_keys]));
  std::vector<int32_t> next(start.begin(), start.end() - 1);
  for_each([&](const T& item) { sorted[next[key(item)]++] = item; });
  for (int32_t k = 0; k < num_keys; ++k) {
    if (start[k + 1] - start[k] > 1) {
      std::sort(sorted.begin() + start[k], sorted.begin() + start[k + 1], less);
    }
  }
  return sorted;
}

}  // namespace graspd
