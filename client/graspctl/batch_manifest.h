// What `graspctl batch` plans: every mesh file of a folder, or the rows of a JSON Lines manifest
// with per-mesh overrides of the plan parameters, and the validated plan of each.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/graspctl/command_line.h"
#include "core/search/budget_planner.h"
#include "core/search/restarts.h"
#include "core/search/solver_parameters.h"
#include "nlohmann/json.hpp"
#include "server/plan_certification.h"

namespace graspd::cli {

// Plan flags as `graspctl plan` spells them (without "--"), each with its value; the switch
// "no-adaptive" has the value "true" or "false".
using PlanFlags = std::map<std::string, std::string>;

// One mesh to plan, as listed: `error` is set for a manifest row that cannot be planned (bad
// JSON, an unknown key, a value of the wrong type); it becomes an error row.
struct BatchInput {
  std::string mesh;     // the path (a manifest's relative paths resolved against its folder)
  int64_t line = 0;     // 1-based manifest line; 0 when listed from a folder
  PlanFlags overrides;  // the row's plan parameters, as plan flags
  absl::Status error;   // OK unless the row is unusable
};

// Every regular file under `dir` (recursively) whose extension graspctl reads (obj, ply, stl,
// off, gltf, glb; any case), sorted by path. InvalidArgument if `dir` is not a folder.
absl::StatusOr<std::vector<BatchInput>> ListMeshFolder(const std::string& dir);

// One manifest line: {"mesh": "path", "r": 0.2, "seed": 3, ...}. Keys are the plan flags with
// '_' or '-' (contacts, mu, r, alpha, cone_edges, levels, top_faces, eta, rho, com [x,y,z],
// reach, max_moved, max_candidates, contact_model, gamma, seed, restarts, init, faces [..],
// budget, budget_evals, format, certify_seconds, certify_nodes) plus "adaptive" and "certify"
// (true/false). InvalidArgument naming the key
// for an unknown key or a value of the wrong type.
absl::StatusOr<BatchInput> ParseManifestRow(const std::string& line,
                                            const std::string& manifest_dir);
// Every non-blank line of the manifest file, in order; a bad row is returned with its error set
// (the run goes on). InvalidArgument only if the file cannot be read.
absl::StatusOr<std::vector<BatchInput>> ReadManifest(const std::string& path);

// The plan flags given on the batch's command line (the defaults of every row).
PlanFlags PlanFlagsOf(const CommandLine& cl);
// Flags that take a value / switches that plan parameters use (what PlanFlags may hold).
std::set<std::string> PlanValueFlags();
std::set<std::string> PlanSwitches();

// A validated plan: what `graspctl plan` would solve with these flags.
struct PlanSpec {
  SolverParameters params;
  RestartOptions options;
  PlanBudget budget;
  std::optional<server::CertifyBudget>
      certify;         // set: certify the answer (graspctl plan --certify)
  std::string format;  // "" = from the extension
  // Every parameter that decides the answer: the row's "parameters" and half its resume key.
  nlohmann::json json;
};
// `base` with `overrides` on top, parsed and validated as `graspctl plan` does.
absl::StatusOr<PlanSpec> ResolvePlanSpec(const PlanFlags& base, const PlanFlags& overrides);

}  // namespace graspd::cli
