#include "core/baselines/fingertip_closing.h"

#include <limits>
#include <optional>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/quality/objective.h"

namespace graspd {
namespace {

// The normalised mesh lies in the unit ball, so a fingertip this far back starts outside it.
constexpr double kApproachDistance = 3.0;

struct Hit {
  double t;
  int32_t face;
};

// First intersection of the ray origin + t * dir (t > 0) with the mesh, by Moeller-Trumbore
// over every face (a few rays per grasp: no acceleration structure needed).
std::optional<Hit> FirstHit(const TriangleMesh& mesh, const ContactSurface& surface,
                            const Vec3& origin, const Vec3& dir) {
  constexpr double kParallel = 1e-14;
  std::optional<Hit> best;
  for (int32_t f = 0; f < mesh.num_faces(); ++f) {
    if (!surface.usable(f)) continue;
    const Vec3& a = mesh.vertices[mesh.faces[f][0]];
    const Vec3 e1 = mesh.vertices[mesh.faces[f][1]] - a;
    const Vec3 e2 = mesh.vertices[mesh.faces[f][2]] - a;
    const Vec3 p = dir.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < kParallel) continue;
    const double inv = 1.0 / det;
    const Vec3 s = origin - a;
    const double u = s.dot(p) * inv;
    if (u < 0 || u > 1) continue;
    const Vec3 q = s.cross(e1);
    const double v = dir.dot(q) * inv;
    if (v < 0 || u + v > 1) continue;
    const double t = e2.dot(q) * inv;
    if (t > 0 && (!best || t < best->t)) best = Hit{t, f};
  }
  return best;
}

}  // namespace

absl::StatusOr<FingertipResult> CloseFingertips(const MeshHierarchy& hierarchy,
                                                const SolverParameters& params, int start_level,
                                                const GraspFaces& start) {
  RETURN_IF_ERROR(ValidateSolverParameters(params));
  if (start_level < 0 || start_level >= hierarchy.num_levels()) {
    return absl::InvalidArgumentError(absl::StrCat("start_level ", start_level,
                                                   " does not exist; the hierarchy has ",
                                                   hierarchy.num_levels(), " levels."));
  }
  const ContactSurface& from = hierarchy.level(start_level).contacts;
  const HierarchyLevel& fine = hierarchy.level(0);
  FingertipResult result;
  GraspReport& g = result.grasp;
  for (int32_t f : start) {
    if (f < 0 || f >= from.num_faces() || !from.usable(f)) {
      return absl::InvalidArgumentError(
          absl::StrCat("start face ", f, " is not a usable face of level ", start_level, "."));
    }
    const Vec3& n = from.inward_normal(f);
    const Vec3 origin = from.midpoint(f) - kApproachDistance * n;
    const std::optional<Hit> hit = FirstHit(fine.mesh_N, fine.contacts, origin, n);
    if (hit) {
      g.faces.push_back(hit->face);
      g.contacts_N.push_back(origin + hit->t * n);
      g.normals.push_back(fine.contacts.inward_normal(hit->face));
    } else {
      ++result.missed_contacts;
      g.faces.push_back(-1);
      g.contacts_N.push_back(from.midpoint(f));
      g.normals.push_back(n);
    }
    g.contacts_O.push_back(hierarchy.frame().ToSource(g.contacts_N.back()));
  }
  const GraspMetrics metrics = EvaluateGraspMetrics(g.contacts_N, g.normals, params.friction,
                                                    params.reach_bound, params.alpha);
  g.level = 0;
  g.q = metrics.q;
  g.reachability = metrics.reachability;
  g.theta = metrics.theta;
  g.force_closed = metrics.force_closed;
  return result;
}

}  // namespace graspd
