// Eq. 5: moving a contact face to the most similar face of a finer level, by a 6-D k-d tree
// over (own-normalised midpoint, inward normal).
#pragma once

#include <memory>
#include <vector>

#include "core/common/eigen_types.h"
#include "core/mesh/contact_surface.h"
#include "core/mesh/normalizing_frame.h"

namespace graspd {

// The 6-D matching key of a face: (frame.ToNormalized(midpoint), inward normal), where
// `frame` is the level's own normalisation (relative to the frame `surface` is in).
Vec6 MatchingKey(const ContactSurface& surface, const NormalizingFrame& frame, int face);

// Nearest-face queries over the usable faces of one level. Immutable once built; queries are
// thread-safe.
class FaceMatcher {
 public:
  FaceMatcher();
  FaceMatcher(const ContactSurface& surface, const NormalizingFrame& frame);
  ~FaceMatcher();
  FaceMatcher(FaceMatcher&&) noexcept;
  FaceMatcher& operator=(FaceMatcher&&) noexcept;

  // The usable face whose key is nearest `key` in Euclidean distance (lowest index on exact
  // ties among up to 4 equidistant faces; larger clusters of identical keys return one of
  // them). -1 if the level has no usable face (or the matcher is default-constructed).
  int Nearest(const Vec6& key) const;

  size_t ByteSize() const;

 private:
  struct Index;
  std::unique_ptr<Index> index_;
};

}  // namespace graspd
