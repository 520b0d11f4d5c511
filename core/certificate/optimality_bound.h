// A certified upper bound on the best Q_mu of any reachable grasp (R <= r) of one level's faces
// (issue 12): branch and bound over multisets of m ClusterTree nodes. Sound at any time: the
// bound is never below the Q of any reachable grasp, and it tightens as the budget grows; when
// the search finishes it is the optimum itself.
//
//   BoundOptions options{.max_seconds = 1, .known_q = answer.q};
//   absl::StatusOr<BoundResult> bound = CertifyOptimalityBound(surface, params, options);
//   double gap = OptimalityGap(bound->upper_bound, answer.q);
#pragma once

#include <cstdint>
#include <functional>

#include "absl/status/statusor.h"
#include "core/common/stop_token.h"
#include "core/mesh/contact_surface.h"
#include "core/search/hill_climbing.h"
#include "core/search/solver_parameters.h"

namespace graspd {

// Sent whenever the bound tightens (or the incumbent improves), and once at the end.
struct BoundProgress {
  double upper_bound = 0.0;  // certified: no reachable grasp has a larger Q
  double incumbent = 0.0;    // the best reachable Q known (found or given)
  int64_t nodes = 0;         // search nodes split so far
  int64_t evaluations = 0;   // exact Q evaluations so far
  double seconds = 0.0;
};

struct BoundOptions {
  // Wall-time budget; <= 0 = none. A node budget alone is deterministic.
  double max_seconds = 1.0;
  int64_t max_nodes = 0;  // search nodes split; 0 = none
  // The search also stops once this many nodes wait in its queue (their memory), still sound.
  int64_t max_queue = 1'000'000;
  // A Q the caller knows some reachable grasp reaches (e.g. the planner's answer): clusters that
  // cannot beat it are pruned at once. It must be a real reachable grasp's Q: a larger value
  // still gives an upper bound (never below it), but "exact" then only says no grasp beats it.
  double known_q = 0.0;
  const StopToken* stop = nullptr;  // stops early (not an error): a looser, sound bound
  std::function<void(const BoundProgress&)> on_progress;
};

struct BoundResult {
  double upper_bound = 0.0;  // >= the Q of every reachable grasp
  double best_q = 0.0;       // the best reachable Q the search itself evaluated (0 if none)
  GraspFaces best_faces;     // its faces, ascending; empty if none
  bool exact = false;        // the search finished: upper_bound = max(best_q, known_q)
  int64_t nodes = 0;         // search nodes split
  int64_t evaluations = 0;   // exact Q evaluations
  double seconds = 0.0;
};

// InvalidArgument for bad parameters (ValidateSolverParameters) or options. Grasps are m-sets of
// distinct usable faces of `surface`, scored as the planner scores them (ascending face order).
absl::StatusOr<BoundResult> CertifyOptimalityBound(const ContactSurface& surface,
                                                   const SolverParameters& params,
                                                   const BoundOptions& options);

// (bound - q) / bound: how far q may be from the best possible; 0 when the bound is 0.
double OptimalityGap(double upper_bound, double q);

}  // namespace graspd
