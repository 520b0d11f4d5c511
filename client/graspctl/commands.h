// graspctl's subcommands. Each returns the process exit code and prints its own errors.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "client/graspctl/command_line.h"
#include "client/graspctl/result_json.h"
#include "client/graspd_client/graspd_client.h"
#include "core/search/budget_planner.h"
#include "core/search/restarts.h"
#include "core/search/solver_parameters.h"
#include "server/plan_certification.h"

namespace graspd::cli {

// In-process, on the core library:
// graspctl quality FILE.json: Q, R, theta, force_closed of every grasp in the file.
int RunQualityCommand(const std::vector<std::string>& args);
// graspctl plan MESH [parameters] [--json OUT]: the multilevel solver (on a server with
// --server HOST:PORT).
int RunPlanCommand(const std::vector<std::string>& args);
// graspctl sample MESH --samples N [parameters] [--json OUT]: the random-sampling baseline.
int RunSampleCommand(const std::vector<std::string>& args);
// graspctl view PLAN.json MESH --html OUT.html: the viewer page of a plan JSON (html_page.h).
int RunViewCommand(const std::vector<std::string>& args);

// On a graspd server (--server HOST:PORT, else $GRASPD_SERVER, else 127.0.0.1:50051):
// The value flags every remote subcommand takes: --server, --timeout, --tls-ca FILE|system,
// --tls-cert FILE, --tls-key FILE, --token-file FILE.
std::set<std::string> RemoteValueFlags();
// graspctl plan MESH --server HOST:PORT ...: what `plan` does, solved (and with `certify`
// certified) by the server.
int RunRemotePlan(const CommandLine& cl, const SolverParameters& params,
                  const RestartOptions& options, const PlanBudget& budget,
                  const std::optional<server::CertifyBudget>& certify);
// graspctl batch (DIR | --manifest FILE) --out RESULTS.jsonl: plans every mesh, in-process or on
// servers, appending one JSON row per mesh (batch_command.cc).
int RunBatchCommand(const std::vector<std::string>& args);
// What batch shares with the remote subcommands: a client of `address` with the TLS, token and
// --timeout flags of `cl`; the addresses of --server A,B,C (else $GRASPD_SERVER, else the
// default); the request's init method; a streamed plan as the core library's types.
absl::StatusOr<client::GraspdClient> ConnectToServer(const CommandLine& cl,
                                                     const std::string& address);
std::vector<std::string> ServerAddresses(const CommandLine& cl);
v1::InitMethod InitMethodForRequest(InitMethod init);
RestartsResult RestartsFromOutcome(const client::PlanOutcome& plan);
MeshSummary MeshSummaryFromServer(const std::string& file, const v1::MeshStats& stats,
                                  const v1::PlanResult& result, const SolverParameters& params);
// A served plan's certification (PlanResult.optimality) in the form the in-process plan prints
// and writes; nullopt when the plan was not certified.
std::optional<server::PlanCertification> CertificationFromResult(const v1::PlanResult& result);
// Adds a served plan's "service" object (and "budget", when the request had one) to its JSON.
void AddServedPlanJson(const std::string& server, const client::PlanOutcome& plan,
                       const PlanBudget& budget, nlohmann::json& j);
// graspctl upload MESH [--format F] [--json OUT]: stores the mesh, prints its id and stats.
int RunUploadCommand(const std::vector<std::string>& args);
// graspctl evaluate MESH --faces F1,F2,... [quality parameters] [--json OUT]: Q, R, theta.
int RunEvaluateCommand(const std::vector<std::string>& args);
// graspctl info MESH|MESH_ID [--json OUT]: a stored mesh's stats and built hierarchies.
int RunInfoCommand(const std::vector<std::string>& args);
// graspctl health: the server's health status; exit 0 iff SERVING.
int RunHealthCommand(const std::vector<std::string>& args);
// graspctl stats [--json OUT]: the server's statistics (GetServerStats).
int RunStatsCommand(const std::vector<std::string>& args);

}  // namespace graspd::cli
