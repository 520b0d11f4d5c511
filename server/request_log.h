// The one-line request logs of graspd and the request ids they carry. A line is key=value
// pairs separated by spaces; every value is one token (client-supplied strings are sanitised)
// except `error`, which is last and quoted. Mesh contents are never logged.
//
//   const std::string id = ChooseRequestId(client_value);  // client's x-request-id or a new one
//   RequestLog entry{.rpc = "Plan", .request_id = id, .mesh_id = mesh_id,
//                    .params_digest = PlanParamsDigest(params, restart_options)};
//   entry.fields.emplace_back("cache_hit", "1");
//   log(FormatRequestLog(entry));
//   // graspd rpc=Plan request_id=... mesh=... params=3f2a... status=OK ms=12.5 cache_hit=1
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/quality/contact_wrenches.h"
#include "core/search/budget_planner.h"
#include "core/search/restarts.h"
#include "core/search/solver_parameters.h"
#include "server/plan_certification.h"

namespace graspd::server {

// The metadata key a client may set and the server always sends back (initial and trailing).
inline constexpr char kRequestIdKey[] = "x-request-id";
inline constexpr size_t kMaxRequestIdLength = 64;

// True iff `id` can be used as given: 1 to kMaxRequestIdLength printable ASCII characters, no
// spaces (so it stays one token of the log line).
bool IsSaneRequestId(absl::string_view id);

// A fresh id, unique within the process and unlikely to repeat across processes: a random
// per-process prefix and a counter, e.g. "5f3a9c1e-17". Thread-safe.
std::string NewRequestId();

// The client's id if it is sane, else a fresh one.
std::string ChooseRequestId(std::optional<absl::string_view> client_id);

// Hex digits kept of the SHA-256 of a parameter string: enough to tell requests apart in logs.
inline constexpr size_t kParamsDigestLength = 12;

// Digests of the *effective* parameters (after defaults), so requests that mean the same share
// one: the first kParamsDigestLength hex digits of SHA-256 of a canonical text. For Plan, the
// restart options are normalised as the solver uses them (`restarts` only counts for random
// initialisation, `initial_faces` only for given faces; the stop token is ignored). A certified
// plan (`certify`, its budget after defaults) digests differently from the same plan without.
std::string PlanParamsDigest(const SolverParameters& params, const RestartOptions& options,
                             const PlanBudget& budget = {},
                             const std::optional<CertifyBudget>& certify = std::nullopt);
std::string QualityParamsDigest(const FrictionModel& friction, double alpha, double reach_bound);

// The canonical texts behind the digests (for tests and debugging).
std::string CanonicalPlanParams(const SolverParameters& params, const RestartOptions& options,
                                const PlanBudget& budget = {},
                                const std::optional<CertifyBudget>& certify = std::nullopt);
std::string CanonicalQualityParams(const FrictionModel& friction, double alpha, double reach_bound);

// One finished request.
struct RequestLog {
  std::string rpc;
  std::string request_id;
  std::string mesh_id;        // empty: none (logged as "-")
  std::string params_digest;  // empty: none or not parsed (logged as "-")
  absl::StatusCode code = absl::StatusCode::kOk;
  std::string error;  // the status message; logged only when code is not OK
  double ms = 0.0;    // total time of the request
  // RPC-specific pairs, logged in order after the common ones (values are sanitised).
  std::vector<std::pair<std::string, std::string>> fields;
};

// "graspd rpc=R request_id=I mesh=M params=P status=S ms=T [k=v ...] [error="..."]", one line.
std::string FormatRequestLog(const RequestLog& entry);

// `value` as one log token: characters outside printable ASCII, spaces and quotes become '?',
// and at most `max_length` characters are kept ("..." marks a cut). "-" for an empty value.
std::string LogToken(absl::string_view value, size_t max_length = 80);

}  // namespace graspd::server
