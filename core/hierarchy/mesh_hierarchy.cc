#include "core/hierarchy/mesh_hierarchy.h"

#include <atomic>
#include <cmath>
#include <thread>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/cgal/quadric_simplification.h"
#include "core/hierarchy/edge_collapse.h"

namespace graspd {
namespace {

// A coarser level is accepted if it has at most this much more than its target (Eq. 3)...
constexpr double kTargetSlack = 0.10;
constexpr int64_t kTargetSlackFaces = 2;
// ...and if it is clearly coarser than the level below.
constexpr double kMinReduction = 0.95;

int64_t TargetFaces(int64_t f0, double gamma, int level) {
  return std::llround(static_cast<double>(f0) * std::pow(gamma, level));
}

absl::Status ValidateMesh(const TriangleMesh& mesh) {
  if (mesh.faces.empty()) return absl::InvalidArgumentError("the mesh has no faces");
  const int64_t nv = mesh.num_vertices();
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int32_t v : mesh.faces[f]) {
      if (v < 0 || v >= nv) {
        return absl::InvalidArgumentError(
            absl::StrCat("face ", f, " references vertex ", v, " of ", nv));
      }
      if (!mesh.vertices[v].allFinite()) {
        return absl::InvalidArgumentError(absl::StrCat("vertex ", v, " is not finite"));
      }
    }
  }
  return absl::OkStatus();
}

// One coarser level of about `target` faces (see LevelSimplifier). A partial result of the
// edge collapser (stopped above the target window) is finished by CGAL rather than redone.
// `second_core_free`: whether level 0's worker is done (the edge collapser then uses that core).
absl::StatusOr<TriangleMesh> SimplifyLevel(const TriangleMesh& previous, int64_t target,
                                           double limit, const HierarchyOptions& options,
                                           const std::atomic<bool>* second_core_free) {
  if (options.simplify_override != nullptr) return options.simplify_override(previous, target);
  if (options.simplifier == LevelSimplifier::kEdgeCollapse) {
    absl::StatusOr<TriangleMesh> fast =
        SimplifyByEdgeCollapse(previous, target, nullptr, {.second_core_free = second_core_free});
    if (fast.ok()) {
      const int64_t got = fast->num_faces();
      if (static_cast<double>(got) <= limit) return fast;
      if (got < previous.num_faces()) return SimplifyByQuadrics(*fast, target);
    }
  }
  return SimplifyByQuadrics(previous, target);
}

// Everything a level derives from its mesh: contacts and adjacency, its own matching frame and
// its k-d tree.
void FillDerivedData(HierarchyLevel& level) {
  level.contacts = ContactSurface(level.mesh_N);
  level.matching_frame = ComputeNormalizingFrame(level.mesh_N);
  level.matcher = FaceMatcher(level.contacts, level.matching_frame);
}

}  // namespace

absl::StatusOr<MeshHierarchy> MeshHierarchy::Build(const TriangleMesh& mesh_O,
                                                   const HierarchyOptions& options) {
  if (options.coarsening_steps < 0 || options.coarsening_steps > 20) {
    return absl::InvalidArgumentError(
        absl::StrCat("coarsening_steps must be in 0..20, got ", options.coarsening_steps));
  }
  if (options.top_faces < 4) {
    return absl::InvalidArgumentError(
        absl::StrCat("top_faces must be at least 4, got ", options.top_faces));
  }
  if (absl::Status st = ValidateMesh(mesh_O); !st.ok()) return st;

  MeshHierarchy h;
  h.frame_ = ComputeNormalizingFrame(mesh_O);
  h.options_ = options;
  const int u = options.coarsening_steps;
  // Room for every level up front: the workers below hold references into levels_.
  h.levels_.reserve(static_cast<size_t>(u) + 1);
  HierarchyLevel& level0 = h.levels_.emplace_back();
  level0.mesh_N = TransformToNormalized(mesh_O, h.frame_);
  const int64_t f0 = mesh_O.num_faces();
  level0.target_faces = f0;
  // Levels below this one get their derived data on a worker, the rest after the loop.
  size_t first_level_derived_here = 1;
  {
    // Level 0's contact data, adjacency and k-d tree (a sizeable part of the work on large
    // meshes) are built on a second thread while the simplifier reads the same mesh; once they
    // are done, the edge collapser splits parts of its passes with a thread of its own.
    std::atomic<bool> level0_done{false};
    std::jthread level0_worker([&level0, &level0_done] {
      FillDerivedData(level0);
      level0_done.store(true, std::memory_order_release);
    });
    // If that worker is done when level 1 exists, level 1's derived data (the bulk of the
    // coarse levels') takes the second core while the remaining coarsenings run.
    std::atomic<bool> level1_done{false};
    std::jthread level1_worker;
    const int64_t o = options.top_faces;
    if (u > 0 && f0 <= o) {
      h.stop_reason_ = absl::StrCat("level 0 has ", f0, " faces, not more than top_faces = ", o);
    } else if (u > 0) {
      const double gamma = std::pow(static_cast<double>(o) / static_cast<double>(f0), 1.0 / u);
      for (int l = 1; l <= u; ++l) {
        const int64_t target = l == u ? o : TargetFaces(f0, gamma, l);
        const TriangleMesh& previous = h.levels_.back().mesh_N;
        const double limit = static_cast<double>(target) * (1.0 + kTargetSlack) + kTargetSlackFaces;
        const std::atomic<bool>* second_core_free =
            level1_worker.joinable() ? &level1_done : &level0_done;
        absl::StatusOr<TriangleMesh> coarser =
            SimplifyLevel(previous, target, limit, options, second_core_free);
        if (!coarser.ok()) {
          h.stop_reason_ = absl::StrCat("level ", l, ": ", coarser.status().message());
          break;
        }
        const int64_t got = coarser->num_faces();
        const int64_t had = previous.num_faces();
        if (static_cast<double>(got) > limit ||
            static_cast<double>(got) > kMinReduction * static_cast<double>(had)) {
          h.stop_reason_ = absl::StrCat("level ", l, ": the simplifier reached ", got,
                                        " faces for a target of ", target, " (from ", had, ")");
          break;
        }
        HierarchyLevel& level = h.levels_.emplace_back();
        level.mesh_N = *std::move(coarser);
        level.target_faces = target;
        if (l == 1 && level0_done.load(std::memory_order_acquire)) {
          level0_worker.join();
          level1_worker = std::jthread([&level, &level1_done] {
            FillDerivedData(level);
            level1_done.store(true, std::memory_order_release);
          });
          first_level_derived_here = 2;
        }
      }
    }
  }  // joins the workers
  for (size_t l = first_level_derived_here; l < h.levels_.size(); ++l) {
    FillDerivedData(h.levels_[l]);
  }
  return h;
}

MeshHierarchy MeshHierarchy::FromLevels(std::vector<TriangleMesh> meshes_N,
                                        std::vector<int64_t> targets, const NormalizingFrame& frame,
                                        const HierarchyOptions& options) {
  MeshHierarchy h;
  h.frame_ = frame;
  h.options_ = options;
  h.levels_.resize(meshes_N.size());
  for (size_t l = 0; l < meshes_N.size(); ++l) {
    h.levels_[l].mesh_N = std::move(meshes_N[l]);
    h.levels_[l].target_faces = targets[l];
  }
  if (h.levels_.empty()) return h;
  {
    // Level 0 (the bulk) on a second thread, the coarser levels here; joined before return.
    std::jthread level0_worker([&h] { FillDerivedData(h.levels_[0]); });
    for (size_t l = 1; l < h.levels_.size(); ++l) FillDerivedData(h.levels_[l]);
  }
  return h;
}

int MeshHierarchy::MatchDown(int fine, int coarse_face) const {
  const HierarchyLevel& coarse = levels_[fine + 1];
  return levels_[fine].matcher.Nearest(
      MatchingKey(coarse.contacts, coarse.matching_frame, coarse_face));
}

size_t MeshHierarchy::ByteSize() const {
  size_t bytes = sizeof(*this) + stop_reason_.capacity();
  for (const HierarchyLevel& level : levels_) {
    bytes += sizeof(HierarchyLevel) - sizeof(ContactSurface) - sizeof(FaceMatcher);
    bytes += level.mesh_N.vertices.capacity() * sizeof(Vec3) +
             level.mesh_N.faces.capacity() * sizeof(std::array<int32_t, 3>);
    bytes += level.contacts.ByteSize() + level.matcher.ByteSize();
  }
  return bytes;
}

}  // namespace graspd
