// graspctl's subcommands that talk to a graspd server through the C++ client library.
#include <cstdlib>
#include <iostream>
#include <map>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "client/graspctl/commands.h"
#include "client/graspctl/output.h"
#include "client/graspctl/result_json.h"
#include "client/graspctl/solver_flags.h"
#include "client/graspd_client/conversions.h"
#include "client/graspd_client/graspd_client.h"
#include "google/protobuf/util/json_util.h"

namespace graspd::cli {
namespace {

using client::GraspdClient;
using client::MeshSource;

constexpr char kDefaultServer[] = "127.0.0.1:50051";

// --server, else $GRASPD_SERVER, else the server's own default address.
std::string ServerAddress(const CommandLine& cl) {
  const char* env = std::getenv("GRASPD_SERVER");
  return cl.GetString("server", env != nullptr && *env != '\0' ? env : kDefaultServer);
}

// --timeout SECONDS for every call.
absl::StatusOr<client::ClientOptions> ClientOptionsFrom(const CommandLine& cl,
                                                        double default_seconds = 600.0) {
  client::ClientOptions options;
  auto seconds = cl.GetDouble("timeout", default_seconds);
  if (!seconds.ok()) return seconds.status();
  if (!(*seconds > 0.0 && *seconds <= 86400.0)) {
    return absl::InvalidArgumentError("--timeout must be in (0, 86400] seconds");
  }
  options.timeout = std::chrono::milliseconds(static_cast<int64_t>(*seconds * 1e3));
  return options;
}

// $NAME if set and not empty, else `fallback`.
std::string EnvOr(const char* name, const std::string& fallback) {
  const char* env = std::getenv(name);
  return env != nullptr && *env != '\0' ? env : fallback;
}

// A client of the server (--server), over TLS when --tls-ca (or $GRASPD_TLS_CA) is given
// ("system": the system's roots), with a client certificate for mutual TLS (--tls-cert and
// --tls-key), sending the bearer token of --token-file (or $GRASPD_TOKEN_FILE, or the token
// itself in $GRASPD_TOKEN) on every call.
absl::StatusOr<GraspdClient> Connect(const CommandLine& cl, client::ClientOptions options,
                                     const std::string& address_override = "") {
  client::ChannelSecurity security;
  const std::string ca = cl.GetString("tls-ca", EnvOr("GRASPD_TLS_CA", ""));
  security.tls = !ca.empty();
  if (ca != "system") security.ca_file = ca;
  security.cert_file = cl.GetString("tls-cert", "");
  security.key_file = cl.GetString("tls-key", "");
  if (security.cert_file.empty() != security.key_file.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key go together (mutual TLS)");
  }
  if (!security.cert_file.empty() && !security.tls) {
    return absl::InvalidArgumentError(
        "--tls-cert needs --tls-ca (the server's CA file, or \"system\")");
  }
  if (const std::string token_file = cl.GetString("token-file", EnvOr("GRASPD_TOKEN_FILE", ""));
      !token_file.empty()) {
    absl::StatusOr<std::string> token = client::ReadTokenFile(token_file);
    if (!token.ok()) return token.status();
    options.auth_token = std::move(*token);
  } else {
    options.auth_token = EnvOr("GRASPD_TOKEN", "");
  }
  const std::string address = address_override.empty() ? ServerAddress(cl) : address_override;
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = client::CreateChannel(address, security);
  if (!channel.ok()) return channel.status();
  return GraspdClient(std::move(*channel), address, std::move(options));
}

// `flags` plus the value flags of every remote subcommand.
std::set<std::string> WithRemoteFlags(std::set<std::string> flags) {
  flags.merge(RemoteValueFlags());
  return flags;
}

absl::StatusOr<MeshSource> ReadMesh(const CommandLine& cl, const std::string& path) {
  auto format = ParseMeshFormat(cl.GetString("format", ""));
  if (!format.ok()) return format.status();
  return MeshSource::FromFile(path, client::MeshFormatToProto(*format));
}

// A message as JSON with the .proto's field names and every field present.
nlohmann::json ProtoJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string text;
  (void)google::protobuf::util::MessageToJsonString(message, &text, options);
  return nlohmann::json::parse(text);
}

std::string StatsLine(const v1::MeshStats& s) {
  return absl::StrFormat(
      "%d vertices, %d faces, bounding radius %g, %s (%d boundary, %d non-manifold edges), %d "
      "zero-area faces, %d re-oriented%s",
      s.vertices(), s.faces(), s.bounding_radius(), s.closed() ? "closed" : "open",
      s.boundary_edges(), s.non_manifold_edges(), s.degenerate_faces(), s.reoriented_faces(),
      s.flipped_inside_out() ? ", flipped inside out" : "");
}

// The whole plan as the core library's types, so PlanJson writes the offline shape.
RestartsResult RestartsFromProto(const client::PlanOutcome& plan) {
  RestartsResult result;
  std::map<int, std::vector<LevelReport>> levels;
  for (const v1::LevelUpdate& u : plan.updates) {
    levels[u.run()].push_back(client::LevelReportFromProto(u));
  }
  for (const v1::RunResult& r : plan.result.runs()) {
    RunResult run = client::RunResultFromProto(r);
    run.levels = std::move(levels[r.run()]);
    result.runs.push_back(std::move(run));
  }
  result.best_run = plan.result.best_run();
  return result;
}

MeshSummary SummaryFromProto(const std::string& file, const v1::MeshStats& stats,
                             const v1::PlanResult& result, const SolverParameters& params) {
  MeshSummary mesh;
  mesh.file = file;
  mesh.vertices = stats.vertices();
  mesh.faces = stats.faces();
  mesh.level_faces.assign(result.level_faces().begin(), result.level_faces().end());
  mesh.stopped_early = static_cast<int>(mesh.level_faces.size()) < params.coarsening_steps + 1;
  mesh.center =
      Vec3(stats.center_original().x(), stats.center_original().y(), stats.center_original().z());
  mesh.scale = stats.bounding_radius();
  mesh.build_seconds = result.build_seconds();
  return mesh;
}

bool WriteJsonOrSay(const std::string& command, const CommandLine& cl, const nlohmann::json& j) {
  if (!cl.Has("json")) return true;
  const std::string out = cl.GetString("json", "");
  if (WriteJsonFile(out, j)) return true;
  std::cerr << "graspctl " << command << ": cannot write " << out << "\n";
  return false;
}

}  // namespace

std::set<std::string> RemoteValueFlags() {
  return {"server", "timeout", "tls-ca", "tls-cert", "tls-key", "token-file"};
}

int RunRemotePlan(const CommandLine& cl, const SolverParameters& params,
                  const RestartOptions& options, const PlanBudget& budget,
                  const std::optional<server::CertifyBudget>& certify) {
  auto client_options = ClientOptionsFrom(cl);
  if (!client_options.ok()) return Fail("plan", client_options.status());
  absl::StatusOr<GraspdClient> connected = Connect(cl, *client_options);
  if (!connected.ok()) return Fail("plan", connected.status());
  const GraspdClient& client = *connected;
  const std::string mesh_file = cl.positional()[0];
  auto mesh = ReadMesh(cl, mesh_file);
  if (!mesh.ok()) return Fail("plan", mesh.status());

  v1::PlanRequest request;
  client::SolverParametersToProto(params, request.mutable_parameters());
  request.set_init_method(InitMethodForRequest(options.init));
  for (int32_t face : options.initial_faces) request.add_initial_faces(face);
  request.set_restarts(options.restarts);
  request.set_seed(options.seed);
  if (budget.active()) {
    request.mutable_budget()->set_seconds(budget.seconds);
    request.mutable_budget()->set_evaluations(budget.evaluations);
  }
  if (certify.has_value()) {
    request.mutable_certify()->set_seconds(certify->seconds);
    request.mutable_certify()->set_nodes(certify->nodes);
  }

  std::cout << "mesh " << mesh_file << " (id " << mesh->id().substr(0, 12) << "): planning on "
            << client.address() << std::endl;
  // With a budget (hundreds of runs): one line per new best instead of one per level.
  auto on_level = [&](const v1::LevelUpdate& update) {
    if (!budget.active()) std::cout << LevelLine(client::LevelReportFromProto(update)) << std::endl;
  };
  auto on_best = [](const v1::BestUpdate& update) {
    std::cout << BestUpdateLine(client::BestUpdateFromProto(update)) << std::endl;
  };
  auto on_bound = [](const v1::BoundUpdate& update) {
    std::cout << BoundUpdateLine({.upper_bound = update.upper_bound(),
                                  .incumbent_q = update.incumbent_q(),
                                  .gap = update.gap(),
                                  .nodes = update.nodes(),
                                  .evaluations = update.evaluations(),
                                  .seconds = update.elapsed_seconds()})
              << std::endl;
  };
  auto plan = client.Plan(*mesh, request, on_level, on_best, on_bound);
  if (!plan.ok()) return Fail("plan", plan.status());
  const v1::PlanResult& result = plan->result;
  std::cout << absl::StrFormat(
      "server: %s%s, queue %.3f s, build %.3f s, solve %.3f s%s\n",
      plan->uploaded ? "mesh uploaded, " : "",
      result.hierarchy_from_cache() ? "hierarchy from cache" : "hierarchy built",
      result.queue_seconds(), result.build_seconds(), result.solve_seconds(),
      plan->request_id.empty() ? "" : ", request " + plan->request_id);
  const RestartsResult restarts = RestartsFromProto(*plan);
  std::cout << BestLine(result.best_run(), restarts.best().final_grasp, plan->seconds) << "\n";
  if (!result.warning().empty()) {
    std::cerr << "graspctl plan: warning: " << result.warning() << "\n";
  }
  const std::optional<server::PlanCertification> certification = CertificationFromResult(result);
  if (certification.has_value()) {
    std::cout << OptimalityLine(*certification) << "\n";
  }
  if (result.has_budget()) {
    std::cout << absl::StrFormat(
        "budget: %d runs counted (%d finished past the budget, not counted), %lld evaluations "
        "(%lld in the coarse search), %.3f s\n",
        result.budget().runs(), result.budget().discarded_runs(),
        static_cast<long long>(result.budget().evaluations()),
        static_cast<long long>(result.budget().coarse_evaluations()), result.budget().seconds());
  }
  if (!cl.Has("json")) return 0;

  // The mesh's stats for the "mesh" object (a plan does not return them).
  auto info = client.GetMesh(mesh->id());
  if (!info.ok()) return Fail("plan", info.status());
  nlohmann::json j = PlanJson(SummaryFromProto(mesh_file, info->stats(), result, params), params,
                              restarts, plan->seconds);
  AddServedPlanJson(client.address(), *plan, budget, j);
  if (certification.has_value() && certify.has_value()) {
    j["optimality"] = OptimalityJson(*certify, *certification);
  }
  return WriteJsonOrSay("plan", cl, j) ? 0 : 1;
}

std::optional<server::PlanCertification> CertificationFromResult(const v1::PlanResult& result) {
  if (!result.has_optimality()) return std::nullopt;
  const v1::Optimality& o = result.optimality();
  return server::PlanCertification{.best = client::GraspReportFromProto(result.best()),
                                   .from_certificate = o.from_certificate(),
                                   .upper_bound = o.upper_bound(),
                                   .gap = o.gap(),
                                   .exact = o.exact(),
                                   .nodes = o.nodes(),
                                   .evaluations = o.evaluations(),
                                   .seconds = o.seconds()};
}

void AddServedPlanJson(const std::string& server, const client::PlanOutcome& plan,
                       const PlanBudget& budget, nlohmann::json& j) {
  const v1::PlanResult& result = plan.result;
  j["service"] = {{"server", server},
                  {"mesh_id", result.mesh_id()},
                  {"uploaded", plan.uploaded},
                  {"hierarchy_from_cache", result.hierarchy_from_cache()},
                  {"queue_seconds", result.queue_seconds()},
                  {"build_seconds", result.build_seconds()},
                  {"solve_seconds", result.solve_seconds()},
                  {"request_id", plan.request_id}};
  if (result.has_budget()) {
    const v1::BudgetReport& b = result.budget();
    j["budget"] = {{"seconds_asked", budget.seconds},
                   {"evaluations_asked", budget.evaluations},
                   {"runs", b.runs()},
                   {"discarded_runs", b.discarded_runs()},
                   {"evaluations", b.evaluations()},
                   {"coarse_evaluations", b.coarse_evaluations()},
                   {"seconds", b.seconds()}};
  }
}

int RunUploadCommand(const std::vector<std::string>& args) {
  auto cl = CommandLine::Parse(args, WithRemoteFlags({"format", "json"}), {});
  if (!cl.ok()) return Fail("upload", cl.status());
  if (cl->positional().size() != 1) {
    std::cerr << "usage: graspctl upload MESH [--server HOST:PORT] [--format F] [--json OUT]\n";
    return 2;
  }
  auto client_options = ClientOptionsFrom(*cl);
  if (!client_options.ok()) return Fail("upload", client_options.status());
  absl::StatusOr<GraspdClient> connected = Connect(*cl, *client_options);
  if (!connected.ok()) return Fail("upload", connected.status());
  const GraspdClient& client = *connected;
  auto mesh = ReadMesh(*cl, cl->positional()[0]);
  if (!mesh.ok()) return Fail("upload", mesh.status());
  auto uploaded = client.Upload(*mesh);
  if (!uploaded.ok()) return Fail("upload", uploaded.status());
  std::cout << uploaded->mesh_id() << "\n"
            << (uploaded->already_present() ? "already stored: " : "stored: ")
            << StatsLine(uploaded->stats()) << "\n";
  return WriteJsonOrSay("upload", *cl, ProtoJson(*uploaded)) ? 0 : 1;
}

int RunEvaluateCommand(const std::vector<std::string>& args) {
  std::set<std::string> value_flags = SolverValueFlags();
  value_flags.merge(WithRemoteFlags({"faces"}));
  auto cl = CommandLine::Parse(args, value_flags, SolverSwitches());
  if (!cl.ok()) return Fail("evaluate", cl.status());
  if (cl->positional().size() != 1 || !cl->Has("faces")) {
    std::cerr << "usage: graspctl evaluate MESH --faces F1,F2,... [--mu MU] [--r R] ... "
                 "[--server HOST:PORT] [--json OUT]\n";
    return 2;
  }
  auto params = ParseSolverParameters(*cl);
  if (!params.ok()) return Fail("evaluate", params.status());
  auto faces = ParseFaceList("faces", cl->GetString("faces", ""));
  if (!faces.ok()) return Fail("evaluate", faces.status());
  auto client_options = ClientOptionsFrom(*cl);
  if (!client_options.ok()) return Fail("evaluate", client_options.status());
  absl::StatusOr<GraspdClient> connected = Connect(*cl, *client_options);
  if (!connected.ok()) return Fail("evaluate", connected.status());
  const GraspdClient& client = *connected;
  auto mesh = ReadMesh(*cl, cl->positional()[0]);
  if (!mesh.ok()) return Fail("evaluate", mesh.status());
  v1::GraspQualityParameters quality;
  client::QualityParametersToProto(*params, &quality);
  auto grasp = client.Evaluate(*mesh, *faces, quality);
  if (!grasp.ok()) return Fail("evaluate", grasp.status());
  const GraspReport report = client::GraspReportFromProto(*grasp);
  std::cout << absl::StrFormat("Q %g  R %g  theta %g  %s\n", report.q, report.reachability,
                               report.theta,
                               report.force_closed ? "force-closed" : "NOT force-closed");
  return WriteJsonOrSay("evaluate", *cl, GraspJson(report)) ? 0 : 1;
}

int RunInfoCommand(const std::vector<std::string>& args) {
  auto cl = CommandLine::Parse(args, WithRemoteFlags({"json"}), {});
  if (!cl.ok()) return Fail("info", cl.status());
  if (cl->positional().size() != 1) {
    std::cerr << "usage: graspctl info MESH|MESH_ID [--server HOST:PORT] [--json OUT]\n";
    return 2;
  }
  auto client_options = ClientOptionsFrom(*cl);
  if (!client_options.ok()) return Fail("info", client_options.status());
  absl::StatusOr<GraspdClient> connected = Connect(*cl, *client_options);
  if (!connected.ok()) return Fail("info", connected.status());
  const GraspdClient& client = *connected;
  // A mesh file is named by its id; anything that is not a readable file is taken as an id.
  std::string mesh_id = cl->positional()[0];
  if (auto mesh = MeshSource::FromFile(mesh_id); mesh.ok()) mesh_id = mesh->id();
  auto info = client.GetMesh(mesh_id);
  if (!info.ok()) return Fail("info", info.status());
  std::cout << info->mesh_id() << "\n" << StatsLine(info->stats()) << "\n";
  if (info->hierarchies().empty()) std::cout << "no hierarchy built yet\n";
  for (const v1::HierarchyInfo& h : info->hierarchies()) {
    std::cout << "hierarchy u=" << h.coarsening_steps() << " o=" << h.top_faces()
              << ": level faces";
    for (int32_t faces : h.level_faces()) std::cout << " " << faces;
    std::cout << "\n";
  }
  return WriteJsonOrSay("info", *cl, ProtoJson(*info)) ? 0 : 1;
}

int RunHealthCommand(const std::vector<std::string>& args) {
  auto cl = CommandLine::Parse(args, WithRemoteFlags({"service"}), {});
  if (!cl.ok()) return Fail("health", cl.status());
  if (!cl->positional().empty()) {
    std::cerr << "usage: graspctl health [--server HOST:PORT] [--service NAME]\n";
    return 2;
  }
  auto client_options = ClientOptionsFrom(*cl, /*default_seconds=*/5.0);
  if (!client_options.ok()) return Fail("health", client_options.status());
  absl::StatusOr<GraspdClient> connected = Connect(*cl, *client_options);
  if (!connected.ok()) return Fail("health", connected.status());
  const GraspdClient& client = *connected;
  auto status = client.Health(cl->GetString("service", ""));
  if (!status.ok()) return Fail("health", status.status());
  std::cout << *status << "\n";
  return *status == "SERVING" ? 0 : 1;
}

int RunStatsCommand(const std::vector<std::string>& args) {
  auto cl = CommandLine::Parse(args, WithRemoteFlags({"json"}), {});
  if (!cl.ok()) return Fail("stats", cl.status());
  if (!cl->positional().empty()) {
    std::cerr << "usage: graspctl stats [--server HOST:PORT] [--json OUT]\n";
    return 2;
  }
  auto client_options = ClientOptionsFrom(*cl, /*default_seconds=*/10.0);
  if (!client_options.ok()) return Fail("stats", client_options.status());
  absl::StatusOr<GraspdClient> connected = Connect(*cl, *client_options);
  if (!connected.ok()) return Fail("stats", connected.status());
  const GraspdClient& client = *connected;
  auto stats = client.GetServerStats();
  if (!stats.ok()) return Fail("stats", stats.status());
  std::cout << absl::StrFormat(
      "uptime %.1f s, %d calls in flight, RSS %.1f MiB, mesh bytes received %d (%.1f MiB)\n",
      stats->uptime_seconds(), stats->in_flight_calls(),
      static_cast<double>(stats->rss_bytes()) / (1 << 20), stats->mesh_bytes_received(),
      static_cast<double>(stats->mesh_bytes_received()) / (1 << 20));
  const v1::WorkerPoolStats& pool = stats->worker_pool();
  std::cout << absl::StrFormat("workers %d (%d active), queue %d/%d, %d completed, %d rejected\n",
                               pool.threads(), pool.active(), pool.queue_depth(),
                               pool.queue_capacity(), pool.completed(), pool.rejected());
  for (const v1::RequestCount& count : stats->requests()) {
    std::cout << absl::StrFormat("requests %-15s %-20s %d\n", count.rpc(), count.code(),
                                 count.count());
  }
  for (const v1::CacheTierStats& tier : stats->cache_tiers()) {
    std::cout << absl::StrFormat(
        "cache %-15s hits %d misses %d builds %d joins %d evictions %d entries %d "
        "%.1f/%.1f MiB\n",
        tier.name(), tier.hits(), tier.misses(), tier.builds(), tier.joins(), tier.evictions(),
        tier.entries(), static_cast<double>(tier.bytes_used()) / (1 << 20),
        static_cast<double>(tier.capacity_bytes()) / (1 << 20));
  }
  const auto print_histogram = [](absl::string_view name, const v1::DurationHistogram& h,
                                  absl::string_view what = "plans") {
    std::cout << absl::StrFormat("%s: %d %s, mean %.1f ms;", name, h.count(), what,
                                 h.count() == 0 ? 0.0 : h.sum_ms() / h.count());
    for (int i = 0; i < h.bucket_counts_size(); ++i) {
      if (h.bucket_counts(i) == 0) continue;
      if (i < h.upper_bounds_ms_size()) {
        std::cout << absl::StrFormat(" <=%gms:%d", h.upper_bounds_ms(i), h.bucket_counts(i));
      } else {
        std::cout << absl::StrFormat(" more:%d", h.bucket_counts(i));
      }
    }
    std::cout << "\n";
  };
  print_histogram("plan queue", stats->plan_queue_ms());
  print_histogram("plan build", stats->plan_build_ms());
  print_histogram("plan solve", stats->plan_solve_ms());
  for (const v1::RpcLatency& latency : stats->request_latency()) {
    print_histogram(absl::StrCat("latency ", latency.rpc()), latency.latency_ms(), "calls");
  }
  return WriteJsonOrSay("stats", *cl, ProtoJson(*stats)) ? 0 : 1;
}

// Shared with graspctl batch (commands.h).
absl::StatusOr<GraspdClient> ConnectToServer(const CommandLine& cl, const std::string& address) {
  auto client_options = ClientOptionsFrom(cl);
  if (!client_options.ok()) return client_options.status();
  return Connect(cl, *client_options, address);
}
std::vector<std::string> ServerAddresses(const CommandLine& cl) {
  std::vector<std::string> addresses;
  for (absl::string_view a : absl::StrSplit(ServerAddress(cl), ',', absl::SkipWhitespace())) {
    addresses.emplace_back(absl::StripAsciiWhitespace(a));
  }
  return addresses;
}
// The request form's starts (random, k-means, given, coarse) map one to one; a polish is never
// a request's start, and the server refuses it if one ever is.
v1::InitMethod InitMethodForRequest(InitMethod init) { return wire::InitMethodToProto(init); }
RestartsResult RestartsFromOutcome(const client::PlanOutcome& plan) {
  return RestartsFromProto(plan);
}
MeshSummary MeshSummaryFromServer(const std::string& file, const v1::MeshStats& stats,
                                  const v1::PlanResult& result, const SolverParameters& params) {
  return SummaryFromProto(file, stats, result, params);
}

}  // namespace graspd::cli
