#include "core/mesh/contact_surface.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace graspd {
namespace {

// A face is a contact candidate iff its normal is numerically meaningful: the cross product
// must be finite and larger than the rounding noise of computing it. The components of
// (b - a) x (c - a) carry an absolute error of a few ulps of L^2 (L the longest edge), so a
// face whose |cross| is below kRelativeAreaFloor * L^2 (about 45 ulps) has no trustworthy
// normal. Exactly zero-area faces (repeated vertex, collinear or coincident corners) fall
// below it too. A healthy sliver (aspect ratio up to ~1e12) stays usable.
constexpr double kRelativeAreaFloor = 1e-14;

}  // namespace

ContactSurface::ContactSurface(const TriangleMesh& mesh) : adjacency_(mesh) {
  const size_t n = mesh.faces.size();
  midpoints_.resize(n);
  inward_normals_.resize(n);
  usable_.assign(n, false);
  num_usable_ = 0;
  for (size_t f = 0; f < n; ++f) {
    const auto& tri = mesh.faces[f];
    const Vec3& a = mesh.vertices[tri[0]];
    const Vec3& b = mesh.vertices[tri[1]];
    const Vec3& c = mesh.vertices[tri[2]];
    midpoints_[f] = (a + b + c) / 3.0;
    const Vec3 cross = (b - a).cross(c - a);
    const double norm = cross.norm();
    const double longest_sq =
        std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
    const bool ok = std::isfinite(norm) && norm > 0.0 && norm > kRelativeAreaFloor * longest_sq &&
                    midpoints_[f].allFinite();
    if (ok) {
      inward_normals_[f] = -cross / norm;
      usable_[f] = true;
      ++num_usable_;
    } else {
      inward_normals_[f] = Vec3::Zero();
    }
  }
}

size_t ContactSurface::ByteSize() const {
  return sizeof(*this) - sizeof(adjacency_) + midpoints_.capacity() * sizeof(Vec3) +
         inward_normals_.capacity() * sizeof(Vec3) + usable_.capacity() / 8 + adjacency_.ByteSize();
}

}  // namespace graspd
