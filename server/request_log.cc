#include "server/request_log.h"

#include <atomic>
#include <cstdint>
#include <random>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/common/content_hash.h"

namespace graspd::server {
namespace {

bool IsTokenChar(char c) { return c > ' ' && c <= '~' && c != '"'; }

// Shortest text that reads back as the same double; -0 is written as 0 (same parameter).
std::string Number(double x) { return absl::StrFormat("%.17g", x + 0.0); }

std::string Vec(const Vec3& v) {
  return absl::StrCat(Number(v.x()), ",", Number(v.y()), ",", Number(v.z()));
}

std::string Digest(absl::string_view canonical) {
  return Sha256Hex(canonical).substr(0, kParamsDigestLength);
}

// Point contacts add nothing, so their digests are the ones logged before soft fingers existed.
std::string Friction(const FrictionModel& friction) {
  std::string text =
      absl::StrCat("mu=", Number(friction.mu), " k=", friction.cone_edges,
                   " z=", Vec(friction.center_of_mass), " rho=", Number(friction.torque_scale));
  if (friction.contact_model == ContactModel::kSoftFinger) {
    absl::StrAppend(&text, " contact=soft gamma=", Number(friction.torsional_friction));
  }
  return text;
}

}  // namespace

bool IsSaneRequestId(absl::string_view id) {
  if (id.empty() || id.size() > kMaxRequestIdLength) return false;
  for (char c : id) {
    if (!IsTokenChar(c)) return false;
  }
  return true;
}

std::string NewRequestId() {
  // The prefix tells processes (replicas, restarts) apart; the counter requests within one.
  static const uint32_t prefix = [] {
    std::random_device device;
    return static_cast<uint32_t>(device());
  }();
  static std::atomic<uint64_t> counter{0};
  return absl::StrFormat("%08x-%d", prefix, counter.fetch_add(1, std::memory_order_relaxed) + 1);
}

std::string ChooseRequestId(std::optional<absl::string_view> client_id) {
  if (client_id.has_value() && IsSaneRequestId(*client_id)) return std::string(*client_id);
  return NewRequestId();
}

std::string CanonicalPlanParams(const SolverParameters& params, const RestartOptions& options,
                                const PlanBudget& budget,
                                const std::optional<CertifyBudget>& certify) {
  std::string text = absl::StrCat(
      "plan/1 m=", params.contacts, " ", Friction(params.friction), " alpha=", Number(params.alpha),
      " r=", Number(params.reach_bound), " u=", params.coarsening_steps, " o=", params.top_faces,
      " eta=", params.eta, " adaptive=", params.adaptive ? 1 : 0,
      " max_candidates=", params.max_candidates_per_step, " max_steps=", params.max_steps_per_level,
      " reach=", params.reach_mode == ReachMode::kStrict ? "strict" : "paper",
      " moved=", params.max_moved_contacts, " init=", InitMethodName(options.init),
      " seed=", options.seed);
  if (budget.active()) {
    absl::StrAppend(&text, " budget_s=", Number(budget.seconds),
                    " budget_evals=", budget.evaluations);
  } else if (options.init == InitMethod::kRandom) {
    absl::StrAppend(&text, " restarts=", options.restarts);
  }
  if (options.init == InitMethod::kGiven) {
    absl::StrAppend(&text, " faces=", absl::StrJoin(options.initial_faces, ","));
  }
  if (certify.has_value()) {
    absl::StrAppend(&text, " certify_s=", Number(certify->seconds),
                    " certify_nodes=", certify->nodes);
  }
  return text;
}

std::string CanonicalQualityParams(const FrictionModel& friction, double alpha,
                                   double reach_bound) {
  return absl::StrCat("quality/1 ", Friction(friction), " alpha=", Number(alpha),
                      " r=", Number(reach_bound));
}

std::string PlanParamsDigest(const SolverParameters& params, const RestartOptions& options,
                             const PlanBudget& budget,
                             const std::optional<CertifyBudget>& certify) {
  return Digest(CanonicalPlanParams(params, options, budget, certify));
}

std::string QualityParamsDigest(const FrictionModel& friction, double alpha, double reach_bound) {
  return Digest(CanonicalQualityParams(friction, alpha, reach_bound));
}

std::string LogToken(absl::string_view value, size_t max_length) {
  if (value.empty()) return "-";
  const bool cut = value.size() > max_length;
  std::string token(value.substr(0, max_length));
  for (char& c : token) {
    if (!IsTokenChar(c)) c = '?';
  }
  if (cut) token += "...";
  return token;
}

std::string FormatRequestLog(const RequestLog& entry) {
  // Long enough for every message the server writes; a client-supplied string inside one
  // (an unknown mesh id, say) cannot blow up the line.
  constexpr size_t kMaxErrorLength = 400;
  std::string line = absl::StrFormat(
      "graspd rpc=%s request_id=%s mesh=%s params=%s status=%s ms=%.1f", LogToken(entry.rpc),
      LogToken(entry.request_id), LogToken(entry.mesh_id), LogToken(entry.params_digest),
      absl::StatusCodeToString(entry.code), entry.ms);
  for (const auto& [key, value] : entry.fields) {
    absl::StrAppend(&line, " ", LogToken(key), "=", LogToken(value));
  }
  if (entry.code != absl::StatusCode::kOk) {
    absl::string_view error = entry.error;
    const bool cut = error.size() > kMaxErrorLength;
    // CEscape keeps the line one line (newlines, quotes and bytes become escapes).
    absl::StrAppend(&line, " error=\"", absl::CEscape(error.substr(0, kMaxErrorLength)),
                    cut ? "..." : "", "\"");
  }
  return line;
}

}  // namespace graspd::server
