#include "core/hierarchy/face_matcher.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>

// Ties inside one result set are broken towards the lower point index (= lower face index,
// since points are stored in ascending face order).
#define NANOFLANN_FIRST_MATCH
#include <nanoflann.hpp>

#include "core/common/huge_page_vector.h"

namespace graspd {

Vec6 MatchingKey(const ContactSurface& surface, const NormalizingFrame& frame, int face) {
  Vec6 key;
  key.head<3>() = frame.ToNormalized(surface.midpoint(face));
  key.tail<3>() = surface.inward_normal(face);
  return key;
}

namespace {

struct KeyCloud {
  HugePageVector<std::array<double, 6>> keys;  // one per usable face, ascending face order
  HugePageVector<int32_t> faces;               // keys[i] belongs to faces[i]

  size_t kdtree_get_point_count() const { return keys.size(); }
  double kdtree_get_pt(uint32_t idx, size_t dim) const { return keys[idx][dim]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox& /*bb*/) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, KeyCloud>,
                                                   KeyCloud, 6, uint32_t>;

// Candidates examined per query: exact ties among up to this many points resolve to the lowest
// face index. Larger clusters of identical keys (not seen on real meshes) may return any one.
constexpr size_t kTieCandidates = 4;

}  // namespace

struct FaceMatcher::Index {
  KeyCloud cloud;
  std::unique_ptr<KdTree> tree;
};

FaceMatcher::FaceMatcher() = default;
FaceMatcher::~FaceMatcher() = default;
FaceMatcher::FaceMatcher(FaceMatcher&&) noexcept = default;
FaceMatcher& FaceMatcher::operator=(FaceMatcher&&) noexcept = default;

FaceMatcher::FaceMatcher(const ContactSurface& surface, const NormalizingFrame& frame)
    : index_(std::make_unique<Index>()) {
  KeyCloud& cloud = index_->cloud;
  cloud.keys.reserve(static_cast<size_t>(surface.num_usable()));
  cloud.faces.reserve(static_cast<size_t>(surface.num_usable()));
  for (int f = 0; f < surface.num_faces(); ++f) {
    if (!surface.usable(f)) continue;
    const Vec6 k = MatchingKey(surface, frame, f);
    cloud.keys.push_back({k[0], k[1], k[2], k[3], k[4], k[5]});
    cloud.faces.push_back(f);
  }
  if (!cloud.keys.empty()) {
    index_->tree =
        std::make_unique<KdTree>(6, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  }
}

int FaceMatcher::Nearest(const Vec6& key) const {
  if (!index_ || !index_->tree) return -1;
  const double query[6] = {key[0], key[1], key[2], key[3], key[4], key[5]};
  uint32_t idx[kTieCandidates];
  double dist[kTieCandidates];
  const size_t n = index_->tree->knnSearch(query, kTieCandidates, idx, dist);
  if (n == 0) return -1;
  int best = index_->cloud.faces[idx[0]];
  for (size_t i = 1; i < n && dist[i] == dist[0]; ++i) {
    best = std::min(best, static_cast<int>(index_->cloud.faces[idx[i]]));
  }
  return best;
}

size_t FaceMatcher::ByteSize() const {
  if (!index_) return sizeof(*this);
  size_t bytes = sizeof(*this) + sizeof(Index) +
                 index_->cloud.keys.capacity() * sizeof(std::array<double, 6>) +
                 index_->cloud.faces.capacity() * sizeof(int32_t);
  if (index_->tree) {
    bytes += sizeof(KdTree) + index_->tree->usedMemory(*index_->tree) +
             index_->tree->vAcc.capacity() * sizeof(uint32_t);
  }
  return bytes;
}

}  // namespace graspd
