// Every parameter of the multilevel solver, with the paper's defaults (Sec. V), and their
// validation. The service and the CLI both fill this struct.
#pragma once

#include <cstdint>

#include "absl/status/status.h"
#include "absl/types/span.h"
#include "core/quality/friction_model.h"
#include "core/quality/objective_parameters.h"

namespace graspd {

// The maximum number of contacts a grasp may have (SolverParameters::contacts <= 8).
inline constexpr int kMaxContacts = 8;

// What a run returns on level 0 (issue 11).
enum class ReachMode {
  // The best grasp by theta among every level-0 candidate evaluated with R <= r (the climb's
  // end whenever that is reachable); the climb's end, marked unreachable, only when no
  // evaluated candidate was reachable. The default of the service and graspctl.
  kStrict,
  // The paper's: the climb's end as it is, R <= r or not (Eq. 2's penalty is soft).
  kPaper,
};

// With up to 3 contacts, automatic hill-climbing steps enumerate the full product of Eq. 4
// (every contact moves) while it has at most this many grasps.
inline constexpr int64_t kAutoFullProductLimit = 1'000'000;

struct SolverParameters {
  int contacts = 3;          // m: contacts per grasp, 2..8
  FrictionModel friction;    // mu = 1, k = 8 cone edges, z = origin, rho = 1, point contacts
  double alpha = 4.0;        // penalty factor of Eq. 2, > 0
  double reach_bound = 0.5;  // r of Eq. 2 (normalised units), > 0
  int coarsening_steps = 4;  // u: levels above the input mesh
  int64_t top_faces = 100;   // o: faces wanted at the top level
  int eta = 1;               // neighbourhood order of Eq. 4, 1..4
  bool adaptive = true;      // use eta = max(eta, 2) while the grasp is not force-closed
  ReachMode reach_mode = ReachMode::kStrict;
  // Contacts one hill-climbing step may move, 0..8; 0 = automatic (MovedContactsPerStep: the
  // full product for m <= 3, 2 then 3 contacts for more, and a final polish on level 0). A value >=
  // contacts is the full product of Eq. 4 (the paper's); a smaller K moves at most K contacts to
  // faces of their eta-neighbourhoods, the others staying where they are.
  int max_moved_contacts = 0;

  // Safety limits, not part of the paper. A hill-climbing step whose neighbourhood has more
  // grasps than this fails with InvalidArgument (the parameters ask for too much work) instead
  // of running for hours. 1..10^10.
  int64_t max_candidates_per_step = 20'000'000;
  int max_steps_per_level = 10'000;  // hill climbing stops here even if it could still improve

  ObjectiveParameters objective() const { return {friction, alpha, reach_bound}; }
};

// InvalidArgument naming the parameter, its value and the allowed range.
absl::Status ValidateSolverParameters(const SolverParameters& params);

// How many contacts hill-climbing steps move (>= contacts: the full product). Steps move at most
// `first` contacts; where none of those improves, one step tries at most `then` from the same
// grasp, and after any improvement steps go back to `first` (a variable neighbourhood descent:
// the climb ends at a local optimum of the wider neighbourhood at the price of mostly cheap
// steps). On the level the answer is read from (level 0), where `then` stalls too, one more
// step moves at most `final_polish` contacts within neighbourhoods one order wider (eta + 1);
// 0 = none.
struct MoveSchedule {
  int first = 0;
  int then = 0;          // >= first
  int final_polish = 0;  // 0..then
};

inline constexpr int64_t kAutoWiderMovesLimit = 20'000;

// The schedule of one step, given step_grasps[k] = the number of grasps of a step that moves at
// most k contacts, k = 0..m (step_grasps[m] is the full product). An explicit max_moved_contacts
// K is {K, K, 0}. Automatic (0), chosen from measurements on the bunny (bench/README.md,
// "Contacts per grasp"):
// - m <= 3: the full product (the paper's, {m, m, 0}) while it has at most
//   kAutoFullProductLimit grasps, else {2, 2, 0};
// - m >= 4: {2, 3, 2} while a 3-contact step has at most kAutoWiderMovesLimit grasps (at eta = 1
//   for m = 4 and 5), else {2, 2, 0}. On the bunny at r = 0.5 (20 seeds) m = 4 takes 0.22 s a
//   run for a median Q of 0.352, the full product 3.3 s for 0.350; without the final polish
//   0.19 s for 0.344. Where 3-contact steps are too large (m >= 6) the polish would be too:
//   m = 8 would take 1.3 s instead of 0.5 s.
MoveSchedule MovedContactsPerStep(const SolverParameters& params,
                                  absl::Span<const int64_t> step_grasps);

// Whether a grasp with reachability R counts as reachable: R <= r (Sec. III-C).
inline bool IsReachable(double reachability, const SolverParameters& params) {
  return reachability <= params.reach_bound;
}

}  // namespace graspd
