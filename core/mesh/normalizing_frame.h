// The normalised frame of SPEC.md: centre at the mean of the distinct used vertex positions,
// scale so the farthest of them is at distance 1.
#pragma once

#include "core/common/eigen_types.h"
#include "core/common/triangle_mesh.h"

namespace graspd {

// p_N = (p_O - center) / scale. Directions (normals) are the same in both frames.
struct NormalizingFrame {
  Vec3 center = Vec3::Zero();  // in the source frame
  double scale = 1.0;          // > 0

  Vec3 ToNormalized(const Vec3& p_source) const { return (p_source - center) / scale; }
  Vec3 ToSource(const Vec3& p_normalized) const { return p_normalized * scale + center; }
};

// Uses only positions that some face references, each distinct position once.
// @pre mesh has at least one face with a vertex away from the others (scale > 0).
NormalizingFrame ComputeNormalizingFrame(const TriangleMesh& mesh);

// A copy of `mesh` with every vertex mapped by frame.ToNormalized.
TriangleMesh TransformToNormalized(const TriangleMesh& mesh, const NormalizingFrame& frame);

}  // namespace graspd
