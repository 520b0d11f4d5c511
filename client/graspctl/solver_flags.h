// The solver flags `plan` and `sample` share, and loading a mesh file into a hierarchy.
#pragma once

#include <optional>
#include <set>
#include <string>

#include "absl/status/statusor.h"
#include "client/graspctl/command_line.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/mesh/mesh_loader.h"
#include "core/search/budget_planner.h"
#include "core/search/restarts.h"
#include "core/search/solver_parameters.h"
#include "server/plan_certification.h"

namespace graspd::cli {

// Flags taking a value / switches that every solver subcommand accepts.
std::set<std::string> SolverValueFlags();
std::set<std::string> SolverSwitches();

// SolverParameters from the flags, validated.
absl::StatusOr<SolverParameters> ParseSolverParameters(const CommandLine& cl);

// --contact-model point|soft and --gamma G into *friction (not yet validated). InvalidArgument
// for an unknown model or --gamma without soft fingers.
absl::Status ParseContactModel(const CommandLine& cl, FrictionModel* friction);

// "F1,F2,..." as face indices. InvalidArgument naming `flag` otherwise.
absl::StatusOr<GraspFaces> ParseFaceList(const std::string& flag, const std::string& text);

// --init random|kmeans|coarse|given, --faces, --seed, --restarts, --budget, --budget-evals
// (plan, in-process or on a server).
std::set<std::string> RestartValueFlags();
absl::StatusOr<RestartOptions> ParseRestartOptions(const CommandLine& cl);
// --budget SECONDS and --budget-evals N; inactive if neither is given. InvalidArgument for a
// value out of range or a budget with --restarts / --init kmeans|coarse.
absl::StatusOr<PlanBudget> ParsePlanBudget(const CommandLine& cl, const RestartOptions& options);

// --certify (a switch), --certify-seconds S and --certify-nodes N (either implies --certify):
// nullopt without any of them; both 0 or unset mean 1 s. InvalidArgument naming the flag for a
// value out of range.
std::set<std::string> CertifyValueFlags();
inline constexpr char kCertifySwitch[] = "certify";
absl::StatusOr<std::optional<server::CertifyBudget>> ParseCertifyBudget(const CommandLine& cl);

struct LoadedHierarchy {
  MeshHierarchy hierarchy;
  MeshLoadReport report;       // what the loader repaired or found
  double build_seconds = 0.0;  // load + validate + coarsen
};
// Reads a mesh file (format from --format or the extension) and builds its hierarchy.
// Repairs the loader made (re-oriented faces, an inside-out mesh) are reported on stderr.
absl::StatusOr<LoadedHierarchy> LoadHierarchy(const std::string& path, const std::string& format,
                                              const SolverParameters& params);

}  // namespace graspd::cli
