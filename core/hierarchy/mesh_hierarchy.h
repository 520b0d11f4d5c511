// The coarsened mesh hierarchy of Sec. IV-B (Eq. 3): level 0 is the input mesh, every further
// level a Garland-Heckbert simplification of the one below, about `top_faces` at the top.
//
//   ASSIGN_OR_RETURN(MeshHierarchy h, MeshHierarchy::Build(mesh_O, {.coarsening_steps = 4}));
//   const HierarchyLevel& top = h.level(h.num_levels() - 1);
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/common/triangle_mesh.h"
#include "core/hierarchy/face_matcher.h"
#include "core/mesh/contact_surface.h"
#include "core/mesh/normalizing_frame.h"

namespace graspd {

// Which quadric simplifier builds the levels. Both collapse edges by Garland-Heckbert plane
// quadrics with the same placement and validity rules: kEdgeCollapse (core/hierarchy/
// edge_collapse.h, the default) on flat arrays in passes, kCgal with CGAL's
// Surface_mesh_simplification, several times slower, kept for comparison. CGAL also takes over
// from kEdgeCollapse for inputs that need repair and for levels it cannot bring to target.
enum class LevelSimplifier { kEdgeCollapse, kCgal };
// Benchmarks only: a simplifier to use instead (same contract as SimplifyByQuadrics).
using SimplifyFunction = absl::StatusOr<TriangleMesh> (*)(const TriangleMesh& mesh,
                                                          int64_t target_faces);

struct HierarchyOptions {
  int coarsening_steps = 4;  // u: levels above level 0 wanted (0 = level 0 only)
  int64_t top_faces = 100;   // o: faces wanted at the top level
  LevelSimplifier simplifier = LevelSimplifier::kEdgeCollapse;
  SimplifyFunction simplify_override = nullptr;  // benchmarks only: replaces `simplifier`
};

// One level. Everything geometric is in level 0's normalised frame, where Q, R, theta live.
struct HierarchyLevel {
  TriangleMesh mesh_N;
  ContactSurface contacts;          // midpoints, inward normals, adjacency
  NormalizingFrame matching_frame;  // the level's own normalisation (Eq. 5), from mesh_N
  FaceMatcher matcher;              // nearest face of *this* level to a 6-D key
  int64_t target_faces = 0;         // |F_0| gamma^l as Eq. 3 asked for it
};

// Immutable once built; safe to share across threads (the service caches it).
class MeshHierarchy {
 public:
  // `mesh_O` is in the caller's frame and must be valid (see LoadMeshFromBytes).
  // InvalidArgument for bad options (coarsening_steps outside 0..20, top_faces < 4).
  static absl::StatusOr<MeshHierarchy> Build(const TriangleMesh& mesh_O,
                                             const HierarchyOptions& options);

  int num_levels() const { return static_cast<int>(levels_.size()); }
  const HierarchyLevel& level(int l) const { return levels_[l]; }
  // Maps the caller's frame to level 0's normalised frame.
  const NormalizingFrame& frame() const { return frame_; }
  const HierarchyOptions& options() const { return options_; }
  // True if the simplifier stopped before the requested number of levels.
  bool stopped_early() const { return num_levels() < options_.coarsening_steps + 1; }
  // Why coarsening stopped early, for users ("" if it did not).
  const std::string& stop_reason() const { return stop_reason_; }

  // The face of level `fine` matching face `coarse_face` of level fine + 1 (Eq. 5).
  int MatchDown(int fine, int coarse_face) const;

  // Approximate heap footprint, for byte-bounded caches.
  size_t ByteSize() const;

  // A versioned, checksummed binary form; Deserialize rebuilds adjacency and k-d trees.
  std::string Serialize() const;
  // DataLoss for a corrupt or truncated blob, FailedPrecondition for an unknown version.
  static absl::StatusOr<MeshHierarchy> Deserialize(absl::string_view bytes);

 private:
  static MeshHierarchy FromLevels(std::vector<TriangleMesh> meshes_N, std::vector<int64_t> targets,
                                  const NormalizingFrame& frame, const HierarchyOptions& options);

  std::vector<HierarchyLevel> levels_;
  NormalizingFrame frame_;
  HierarchyOptions options_;
  std::string stop_reason_;
};

}  // namespace graspd
