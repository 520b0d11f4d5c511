// Certifying a planned answer (PlanRequest.certify, `graspctl plan --certify`): the
// certificate search of core/certificate run on level 0 after the solve, seeded with the
// answer's Q, its progress throttled for streaming, and the answer replaced by the search's own
// best grasp when that is better. Transport-free (core types only), so the service, graspctl's
// in-process plan and unit tests share it.
//
//   ASSIGN_OR_RETURN(CertifyBudget budget, MakeCertifyBudget(seconds, nodes));
//   ASSIGN_OR_RETURN(PlanCertification c,
//                    CertifyPlannedAnswer(hierarchy, params, answer, budget, &stop, on_update));
//   const GraspReport& best = c.best;  // the answer, or the certificate's better grasp
#pragma once

#include <cstdint>
#include <functional>

#include "absl/status/statusor.h"
#include "core/certificate/optimality_bound.h"
#include "core/common/stop_token.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/search/multilevel_solver.h"
#include "core/search/solver_parameters.h"

namespace graspd::server {

// The certificate search's own budget. Both 0 means kDefaultCertifySeconds.
struct CertifyBudget {
  double seconds = 0.0;  // wall time, 0..kMaxCertifySeconds; 0 = no time limit
  int64_t nodes = 0;     // search nodes split, 0..kMaxCertifyNodes; 0 = no node limit
};
inline constexpr double kDefaultCertifySeconds = 1.0;
inline constexpr double kMaxCertifySeconds = 600.0;
inline constexpr int64_t kMaxCertifyNodes = 1'000'000'000;

// The budget of (seconds, nodes) as a request gives them; InvalidArgument naming the field
// (`field_prefix` + "seconds" / "nodes") and its range for a value out of range.
absl::StatusOr<CertifyBudget> MakeCertifyBudget(double seconds, int64_t nodes,
                                                const char* field_prefix = "certify.");

// At most one update per `min_interval_seconds` of search time, the first one always: what
// a stream can carry without drowning the result.
class ProgressThrottle {
 public:
  explicit ProgressThrottle(double min_interval_seconds) : min_interval_(min_interval_seconds) {}
  // True iff an update at `seconds` (since the search started) should be sent; then it counts
  // as the last sent.
  bool Admit(double seconds);

 private:
  double min_interval_;
  double last_sent_ = 0.0;
  bool sent_any_ = false;
};
inline constexpr double kBoundUpdateIntervalSeconds = 0.1;  // ~10 updates a second

// One update of the bound as the caller streams it.
struct CertifyProgress {
  double upper_bound = 0.0;  // no reachable grasp of level 0 has a larger Q
  double incumbent_q = 0.0;  // the best reachable Q known (the answer's or the search's)
  double gap = 0.0;          // OptimalityGap(upper_bound, incumbent_q)
  int64_t nodes = 0;
  int64_t evaluations = 0;
  double seconds = 0.0;  // since the search started
};
using CertifyProgressCallback = std::function<void(const CertifyProgress&)>;

struct PlanCertification {
  // The answer to return: `answer`, or the certificate's better reachable grasp (level 0).
  GraspReport best;
  bool from_certificate = false;  // best is the certificate's grasp
  double upper_bound = 0.0;       // >= best.q when best is reachable
  double gap = 0.0;               // (upper_bound - best.q) / upper_bound; best.q = 0 if unreachable
  bool exact = false;             // the search finished: upper_bound is the optimum
  int64_t nodes = 0;
  int64_t evaluations = 0;
  double seconds = 0.0;
};

// Certifies `answer` (a level-0 grasp of `hierarchy` planned with `params`) within `budget`.
// `on_update` (may be null) sees throttled progress (ProgressThrottle at
// kBoundUpdateIntervalSeconds), upper bounds never increasing, and always a last update equal
// to the result's bound; it runs on the calling thread. A fired `stop` ends the search early,
// not with an error: the looser bound is still sound (the caller decides whether to report
// it). InvalidArgument for bad parameters.
absl::StatusOr<PlanCertification> CertifyPlannedAnswer(
    const MeshHierarchy& hierarchy, const SolverParameters& params, const GraspReport& answer,
    const CertifyBudget& budget, const StopToken* stop = nullptr,
    const CertifyProgressCallback& on_update = nullptr);

}  // namespace graspd::server
