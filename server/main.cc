// graspd: the grasp-planning gRPC server.
//
//   graspd --address 127.0.0.1:50051 --workers 4 --queue 16
//
// SIGINT / SIGTERM drain the server: it stops accepting calls, lets in-flight ones finish
// within --grace_seconds (then cancels them), and exits 0. Flags out of range are reported
// and graspd exits 2 before listening.
//
// Replicas (--redis HOST:PORT): several graspd processes share meshes and hierarchies through
// one Redis server. Each keeps its local LRUs (--mesh_bytes, --cache_bytes) in front; behind
// them Redis holds every uploaded mesh's bytes (graspd:v1:mesh:<sha256>) and every built
// hierarchy (graspd:v1:hier:<sha256>:<u>:<o>, MeshHierarchy::Serialize: versioned and
// checksummed), each SET with a TTL of --redis_ttl_seconds and only if at most
// --redis_max_entry_bytes. So a mesh uploaded to one replica can be planned on any, and a
// hierarchy built by one is loaded, not rebuilt, by the others (single flight still holds per
// process). Redis is a cache, never a dependency: an unreachable or slow Redis (connects and
// commands bounded by --redis_timeout_ms) or a corrupt entry logs one line and the request is
// served from local work; after a failure graspd leaves Redis alone for a backoff (0.5 s
// doubling to 8 s) and then reconnects lazily. The request log says which tier answered
// (Plan: load=cached|redis|..., hierarchy=cached|redis|built|joined). Without --redis graspd
// keeps everything in-process, as before.
//
// Security (all off by default: plaintext, no token, as before). --tls_cert_file and
// --tls_key_file serve TLS; --tls_client_ca_file also requires and verifies client certificates
// (mutual TLS). --auth_token_file (and/or $GRASPD_AUTH_TOKEN) holds bearer tokens, one per
// line: every GraspPlanner call must then send "authorization: Bearer <token>" or it ends
// UNAUTHENTICATED. grpc.health.v1.Health and reflection stay open (kubelet gRPC probes cannot
// send metadata; reflection only describes the public API); --health_address serves health
// alone in plaintext on a second port, for probes that cannot do TLS either. Tokens live in a
// file, not on the command line, so they never show in ps; the request log never prints
// metadata values.
//
// Metrics (off by default): --metrics_address HOST:PORT serves GET /metrics in plaintext HTTP,
// the numbers of GetServerStats in the Prometheus text format (server/metrics_exposition.h),
// without a token; port 0 picks a free port (see --metrics_port_file). It answers while the
// server drains and stops with it.
//
// Connection limits: --max_concurrent_streams per connection; the server pings a connection
// after --keepalive_seconds without traffic and closes it if no ack comes within
// --keepalive_timeout_seconds (dead clients and half-open TCP are reaped), even when no call
// is open; a connection without calls for --max_connection_idle_seconds gets a GOAWAY (gRPC
// clients reconnect transparently on their next call). Clients may send keepalive pings of
// their own, also without calls, as often as every kMinClientPingIntervalMs; faster pings are
// answered with GOAWAY(too_many_pings) after gRPC's default two strikes.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/security/server_credentials.h"
#include "proto/linked_descriptors.h"
#include "server/grasp_planner_service.h"
#include "server/hierarchy_cache.h"
#include "server/listen_address.h"
#include "server/mesh_store.h"
#include "server/metrics_exposition.h"
#include "server/metrics_http_server.h"
#include "server/redis_blob_store.h"
#include "server/security.h"
#include "server/worker_pool.h"

ABSL_FLAG(std::string, address, "127.0.0.1:50051",
          "host:port to listen on; port 0 picks a free port (see --port_file)");
// hardware_concurrency() may be 0 (unknown); the default must still be valid.
ABSL_FLAG(int, workers, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())),
          "worker threads that load meshes, build hierarchies and solve");
ABSL_FLAG(int, queue, 16, "requests that may wait for a worker before RESOURCE_EXHAUSTED");
ABSL_FLAG(int64_t, cache_bytes, int64_t{512} << 20, "bytes of built hierarchies kept (LRU)");
ABSL_FLAG(int64_t, mesh_bytes, int64_t{256} << 20, "bytes of decoded meshes kept (LRU)");
ABSL_FLAG(int64_t, max_upload_bytes, int64_t{64} << 20,
          "largest accepted upload, bytes; a gzip upload may decompress to at most as many");
ABSL_FLAG(int64_t, max_inline_bytes, int64_t{4} << 20,
          "largest mesh accepted inline in a PlanRequest, bytes");
ABSL_FLAG(int64_t, max_faces, graspd::server::MeshStoreOptions{}.max_faces,
          "largest mesh accepted (uploaded or inline), triangles after fan triangulation");
ABSL_FLAG(std::string, port_file, "", "if set, the bound port is written to this file");
ABSL_FLAG(std::string, redis, "",
          "HOST:PORT of a Redis shared by replicas (meshes and hierarchies behind the local "
          "LRUs); empty: none");
ABSL_FLAG(int64_t, redis_ttl_seconds, 24 * 3600, "expiry of every entry graspd SETs in Redis");
ABSL_FLAG(int64_t, redis_max_entry_bytes, int64_t{64} << 20,
          "larger meshes / serialised hierarchies are not stored in Redis");
ABSL_FLAG(int, redis_timeout_ms, 200,
          "bound of every Redis connect and socket read/write; beyond it Redis counts as down");
ABSL_FLAG(double, grace_seconds, 10.0,
          "on SIGINT/SIGTERM, how long in-flight calls may run before they are cancelled");
ABSL_FLAG(int, stats_log_seconds, 60,
          "log one stats line (GetServerStats in brief) to stderr this often, seconds; 0 = never");
ABSL_FLAG(std::string, tls_cert_file, "",
          "PEM certificate chain of the server; with --tls_key_file graspd serves TLS instead of "
          "plaintext");
ABSL_FLAG(std::string, tls_key_file, "", "PEM private key (unencrypted) of --tls_cert_file");
ABSL_FLAG(std::string, tls_client_ca_file, "",
          "PEM CA certificate(s): enables mutual TLS, every client must present a certificate "
          "signed by one of them (needs --tls_cert_file)");
ABSL_FLAG(std::string, auth_token_file, "",
          "file of bearer tokens, one per line ('#' comments): every GraspPlanner call must send "
          "'authorization: Bearer <token>' with one of them (also $GRASPD_AUTH_TOKEN); health and "
          "reflection stay open");
ABSL_FLAG(std::string, health_address, "",
          "if set, also serve grpc.health.v1 (and reflection) alone on this host:port, in "
          "plaintext and without a token: for probes that cannot do TLS (Kubernetes' gRPC "
          "probes); empty: none");
ABSL_FLAG(std::string, metrics_address, "",
          "if set, serve Prometheus metrics (GET /metrics, plaintext HTTP, no token) on this "
          "host:port; port 0 picks a free port (see --metrics_port_file); empty: none");
ABSL_FLAG(std::string, metrics_port_file, "",
          "if set, the bound --metrics_address port is written to this file");
ABSL_FLAG(int, max_concurrent_streams, 100, "concurrent calls per client connection");
ABSL_FLAG(int, keepalive_seconds, 60,
          "ping a connection after this long without traffic (also when no call is open)");
ABSL_FLAG(int, keepalive_timeout_seconds, 20,
          "close a connection whose keepalive ping is not acknowledged within this");
ABSL_FLAG(int, max_connection_idle_seconds, 300,
          "send GOAWAY to a connection without calls for this long; 0 = never");

namespace {

// Beyond these a value is a typo, not a configuration (and some would overflow below).
constexpr int kMaxWorkers = 4096;
constexpr int kMaxQueue = 1'000'000;
constexpr int64_t kMaxInlineBytes = int64_t{1} << 30;  // gRPC messages are limited to 2 GiB
constexpr int64_t kMaxFaces = INT32_MAX;               // face indices are int32
constexpr double kMaxGraceSeconds = 24 * 3600;
// Client keepalive pings may come this often, also without calls (more often: GOAWAY).
constexpr int kMinClientPingIntervalMs = 10'000;

// Every flag out of its range, one message each (empty: all fine). Checked instead of clamped:
// a server silently running with other limits than asked for is worse than one that refuses.
std::vector<std::string> FlagErrors(const std::vector<char*>& positional) {
  std::vector<std::string> errors;
  for (size_t i = 1; i < positional.size(); ++i) {  // [0] is the program
    errors.push_back(absl::StrCat("unexpected argument \"", positional[i],
                                  "\": graspd takes flags only (see --help)"));
  }
  auto check_int = [&](absl::string_view name, int64_t value, int64_t min, int64_t max) {
    if (value >= min && value <= max) return;
    errors.push_back(absl::StrCat("--", name, " = ", value, " is out of range: it must be ",
                                  max == INT64_MAX ? absl::StrCat("at least ", min)
                                                   : absl::StrCat("from ", min, " to ", max)));
  };
  check_int("workers", absl::GetFlag(FLAGS_workers), 1, kMaxWorkers);
  check_int("queue", absl::GetFlag(FLAGS_queue), 0, kMaxQueue);
  // 0 is allowed where it means "none": no hierarchy kept, no inline meshes.
  check_int("cache_bytes", absl::GetFlag(FLAGS_cache_bytes), 0, INT64_MAX);
  check_int("mesh_bytes", absl::GetFlag(FLAGS_mesh_bytes), 1, INT64_MAX);
  check_int("max_upload_bytes", absl::GetFlag(FLAGS_max_upload_bytes), 1, INT64_MAX);
  check_int("max_inline_bytes", absl::GetFlag(FLAGS_max_inline_bytes), 0, kMaxInlineBytes);
  check_int("max_faces", absl::GetFlag(FLAGS_max_faces), 1, kMaxFaces);
  check_int("redis_ttl_seconds", absl::GetFlag(FLAGS_redis_ttl_seconds), 1, 365 * 24 * 3600);
  check_int("redis_max_entry_bytes", absl::GetFlag(FLAGS_redis_max_entry_bytes), 0,
            int64_t{512} << 20);  // Redis's largest string
  check_int("redis_timeout_ms", absl::GetFlag(FLAGS_redis_timeout_ms), 1, 60'000);
  if (const std::string redis = absl::GetFlag(FLAGS_redis); !redis.empty()) {
    if (absl::StatusOr<graspd::server::RedisBlobStoreOptions> parsed =
            graspd::server::ParseRedisAddress(redis);
        !parsed.ok()) {
      errors.push_back(absl::StrCat("--redis: ", parsed.status().message()));
    }
  }
  check_int("stats_log_seconds", absl::GetFlag(FLAGS_stats_log_seconds), 0, 24 * 3600);
  const double grace = absl::GetFlag(FLAGS_grace_seconds);
  if (!(grace >= 0.0 && grace <= kMaxGraceSeconds)) {  // NaN fails too
    errors.push_back(absl::StrCat("--grace_seconds = ", grace,
                                  " is out of range: it must be from 0 to ", kMaxGraceSeconds));
  }
  check_int("max_concurrent_streams", absl::GetFlag(FLAGS_max_concurrent_streams), 1, 100'000);
  check_int("keepalive_seconds", absl::GetFlag(FLAGS_keepalive_seconds), 1, 24 * 3600);
  check_int("keepalive_timeout_seconds", absl::GetFlag(FLAGS_keepalive_timeout_seconds), 1, 3600);
  check_int("max_connection_idle_seconds", absl::GetFlag(FLAGS_max_connection_idle_seconds), 0,
            7 * 24 * 3600);
  if (absl::GetFlag(FLAGS_address).empty()) {
    errors.push_back("--address is empty: give host:port, e.g. 127.0.0.1:50051");
  } else if (absl::Status s =
                 graspd::server::ValidateListenAddress("address", absl::GetFlag(FLAGS_address));
             !s.ok()) {
    errors.push_back(std::string(s.message()));
  }
  if (const std::string health = absl::GetFlag(FLAGS_health_address); !health.empty()) {
    if (absl::Status s = graspd::server::ValidateListenAddress("health_address", health); !s.ok()) {
      errors.push_back(std::string(s.message()));
    }
  }
  if (const std::string metrics = absl::GetFlag(FLAGS_metrics_address); !metrics.empty()) {
    if (absl::StartsWith(metrics, "unix:") || absl::StartsWith(metrics, "unix-abstract:")) {
      errors.push_back(absl::StrCat("--metrics_address \"", metrics,
                                    "\" is a unix socket: metrics are served on TCP, give "
                                    "host:port, e.g. 0.0.0.0:9090"));
    } else if (absl::Status s = graspd::server::ValidateListenAddress("metrics_address", metrics);
               !s.ok()) {
      errors.push_back(std::string(s.message()));
    } else if (absl::Status s = graspd::server::MetricsHttpServer::CheckAddress(metrics); !s.ok()) {
      errors.push_back(absl::StrCat("--metrics_address = ", s.message()));
    }
  } else if (!absl::GetFlag(FLAGS_metrics_port_file).empty()) {
    errors.push_back("--metrics_port_file needs --metrics_address (no metrics port otherwise)");
  }
  return errors;
}

// What --tls_* and --auth_token_file / $GRASPD_AUTH_TOKEN configure, read and checked.
struct Security {
  std::shared_ptr<grpc::ServerCredentials> credentials;  // insecure unless TLS
  std::string description;                               // for the start-up line
  std::unique_ptr<graspd::server::BearerTokenAuth> auth;
};

// Reads and checks every security file (readable, PEM that loads, key matching the
// certificate, tokens well-formed): a misconfigured server refuses to start instead of
// failing every handshake. Messages name the flag and file, never a token.
Security LoadSecurity(std::vector<std::string>* errors) {
  using graspd::server::ReadSecretFile;
  Security security;
  const std::string cert_file = absl::GetFlag(FLAGS_tls_cert_file);
  const std::string key_file = absl::GetFlag(FLAGS_tls_key_file);
  const std::string client_ca_file = absl::GetFlag(FLAGS_tls_client_ca_file);
  const auto add = [&](const absl::Status& status) {
    if (!status.ok()) errors->push_back(std::string(status.message()));
    return status.ok();
  };
  if (cert_file.empty() != key_file.empty()) {
    errors->push_back(
        "--tls_cert_file and --tls_key_file go together: give both (TLS) or neither "
        "(plaintext)");
  }
  if (!client_ca_file.empty() && cert_file.empty()) {
    errors->push_back(
        "--tls_client_ca_file (mutual TLS) needs TLS: give --tls_cert_file and --tls_key_file "
        "too");
  }
  if (!cert_file.empty() && !key_file.empty()) {
    absl::StatusOr<std::string> cert = ReadSecretFile("--tls_cert_file", cert_file);
    absl::StatusOr<std::string> key = ReadSecretFile("--tls_key_file", key_file);
    if (add(cert.status()) && add(key.status()) &&
        add(graspd::server::CheckKeyMatchesCertificate(*cert, *key))) {
      grpc::SslServerCredentialsOptions options(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
      options.pem_key_cert_pairs.push_back({.private_key = *key, .cert_chain = *cert});
      security.description = "TLS";
      bool ok = true;
      if (!client_ca_file.empty()) {
        absl::StatusOr<std::string> ca = ReadSecretFile("--tls_client_ca_file", client_ca_file);
        ok = add(ca.status()) &&
             add(graspd::server::CheckCertificatesPem("--tls_client_ca_file", *ca));
        if (ok) {
          options.pem_root_certs = *ca;
          options.client_certificate_request =
              GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
          security.description = "mutual TLS";
        }
      }
      if (ok) security.credentials = grpc::SslServerCredentials(options);
    }
  }
  if (security.credentials == nullptr) {
    security.credentials = grpc::InsecureServerCredentials();
    security.description = "plaintext";
  }
  std::vector<std::string> tokens;
  if (const std::string token_file = absl::GetFlag(FLAGS_auth_token_file); !token_file.empty()) {
    absl::StatusOr<std::string> text = ReadSecretFile("--auth_token_file", token_file);
    if (add(text.status())) {
      absl::StatusOr<std::vector<std::string>> parsed = graspd::server::ParseTokenFile(*text);
      if (parsed.ok()) {
        tokens = std::move(*parsed);
      } else {
        errors->push_back(
            absl::StrCat("--auth_token_file ", token_file, " ", parsed.status().message()));
      }
    }
  }
  if (const char* env = std::getenv("GRASPD_AUTH_TOKEN"); env != nullptr && *env != '\0') {
    absl::StatusOr<std::vector<std::string>> parsed = graspd::server::ParseTokenFile(env);
    if (parsed.ok()) {
      tokens.insert(tokens.end(), parsed->begin(), parsed->end());
    } else {
      errors->push_back(absl::StrCat("$GRASPD_AUTH_TOKEN ", parsed.status().message()));
    }
  }
  if (!tokens.empty()) {
    security.auth = std::make_unique<graspd::server::BearerTokenAuth>(tokens);
  }
  return security;
}

bool WritePortFile(const std::string& path, int port) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << port << "\n";
    if (!out.good()) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

}  // namespace

namespace {

// The shared store as two GetServerStats tiers. Redis keeps no byte count we could read
// cheaply, so bytes_used and capacity_bytes stay 0.
void AddRedisTier(const char* name, const graspd::server::RedisTierStats& stats,
                  graspd::v1::GetServerStatsResponse* out) {
  graspd::v1::CacheTierStats* tier = out->add_cache_tiers();
  tier->set_name(name);
  tier->set_hits(stats.hits);
  tier->set_misses(stats.misses);
  tier->set_builds(stats.puts);
  tier->set_build_failures(stats.errors);
  tier->set_evictions(stats.discarded);
}
void AddRedisTiers(const graspd::server::RedisStoreStats& stats,
                   graspd::v1::GetServerStatsResponse* out) {
  AddRedisTier("redis_mesh", stats.mesh, out);
  AddRedisTier("redis_hierarchy", stats.hierarchy, out);
}

}  // namespace

int main(int argc, char** argv) {
  // --help lists graspd's own flags (those of this file), not gRPC's or abseil's.
  absl::FlagsUsageConfig usage;
  usage.contains_help_flags = [](absl::string_view file) {
    return absl::EndsWith(file, "server/main.cc");
  };
  absl::SetFlagsUsageConfig(usage);
  absl::SetProgramUsageMessage(
      "the grasp-planning gRPC server (README.md, \"The service\").\n"
      "  graspd --address 127.0.0.1:50051 --workers 4 --queue 16\n"
      "SIGINT / SIGTERM drain it. Flags out of range are reported and graspd exits 2.");
  const std::vector<char*> positional = absl::ParseCommandLine(argc, argv);
  if (const std::vector<std::string> errors = FlagErrors(positional); !errors.empty()) {
    for (const std::string& error : errors) std::cerr << "graspd: " << error << "\n";
    return 2;
  }

  // Signals are taken by one thread with sigwait (Server::Shutdown must not run in a handler);
  // block them before any other thread starts so every thread inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  // After the mask: the server credentials start gRPC's threads.
  std::vector<std::string> security_errors;
  Security security = LoadSecurity(&security_errors);
  if (!security_errors.empty()) {
    for (const std::string& error : security_errors) std::cerr << "graspd: " << error << "\n";
    return 2;
  }

  using graspd::server::GraspPlannerService;
  // Every value below was range-checked by FlagErrors.
  graspd::server::WorkerPool pool(
      {.threads = absl::GetFlag(FLAGS_workers),
       .queue_capacity = static_cast<size_t>(absl::GetFlag(FLAGS_queue))});
  // The shared tier (--redis), behind both local caches; it outlives them. Connects lazily.
  std::unique_ptr<graspd::server::RedisBlobStore> redis;
  if (const std::string address = absl::GetFlag(FLAGS_redis); !address.empty()) {
    graspd::server::RedisBlobStoreOptions options = *graspd::server::ParseRedisAddress(address);
    const std::chrono::milliseconds timeout(absl::GetFlag(FLAGS_redis_timeout_ms));
    options.connect_timeout = timeout;
    options.command_timeout = timeout;
    options.ttl = std::chrono::seconds(absl::GetFlag(FLAGS_redis_ttl_seconds));
    options.max_entry_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_redis_max_entry_bytes));
    options.pool_size = static_cast<size_t>(absl::GetFlag(FLAGS_workers));
    redis = std::make_unique<graspd::server::RedisBlobStore>(std::move(options));
    std::cerr << "graspd: shared cache redis " << redis->address() << " (ttl "
              << absl::GetFlag(FLAGS_redis_ttl_seconds) << " s, entries up to "
              << absl::GetFlag(FLAGS_redis_max_entry_bytes) << " bytes)" << std::endl;
  }
  graspd::server::MeshStore meshes(
      {.capacity_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_mesh_bytes)),
       .max_faces = absl::GetFlag(FLAGS_max_faces),
       .max_decompressed_bytes = absl::GetFlag(FLAGS_max_upload_bytes),
       .shared = redis.get()});
  graspd::server::HierarchyCache hierarchies(static_cast<size_t>(absl::GetFlag(FLAGS_cache_bytes)),
                                             redis.get());
  GraspPlannerService service(
      &meshes, &hierarchies, &pool,
      {.max_upload_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_max_upload_bytes)),
       .max_inline_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_max_inline_bytes)),
       .extra_stats =
           [&redis](graspd::v1::GetServerStatsResponse* out) {
             if (redis != nullptr) AddRedisTiers(redis->stats(), out);
           },
       .auth = security.auth.get()});

  // Keeps graspd.proto and health.proto linked in so reflection can describe both.
  for (const google::protobuf::FileDescriptor* file : graspd::proto::LinkedFileDescriptors()) {
    (void)file;
  }
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();

  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(absl::GetFlag(FLAGS_address), security.credentials, &port);
  // An inline mesh plus the rest of its PlanRequest (and any upload chunk up to 1 MiB).
  builder.SetMaxReceiveMessageSize(
      static_cast<int>(absl::GetFlag(FLAGS_max_inline_bytes) + (int64_t{1} << 20)));
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS,
                             absl::GetFlag(FLAGS_max_concurrent_streams));
  // Keepalive (see the top of this file): reap dead peers, tolerate well-behaved client pings.
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS,
                             absl::GetFlag(FLAGS_keepalive_seconds) * 1000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS,
                             absl::GetFlag(FLAGS_keepalive_timeout_seconds) * 1000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);  // server pings: no cap
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
                             kMinClientPingIntervalMs);
  if (const int idle = absl::GetFlag(FLAGS_max_connection_idle_seconds); idle > 0) {
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_IDLE_MS, idle * 1000);
  }
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    std::cerr << "graspd: cannot listen on " << absl::GetFlag(FLAGS_address) << "\n";
    pool.Shutdown();
    return 1;
  }
  // --health_address: a second server holding only the default health service (and
  // reflection, a global plugin), plaintext, for probes that cannot do TLS or send tokens. It
  // mirrors the main server's health: SERVING now, NOT_SERVING from the start of a drain.
  std::unique_ptr<grpc::Server> health_server;
  if (const std::string address = absl::GetFlag(FLAGS_health_address); !address.empty()) {
    grpc::ServerBuilder health_builder;
    int health_port = 0;
    health_builder.AddListeningPort(address, grpc::InsecureServerCredentials(), &health_port);
    health_server = health_builder.BuildAndStart();
    if (health_server == nullptr || health_port == 0) {
      std::cerr << "graspd: cannot listen on --health_address " << address << "\n";
      server->Shutdown();
      pool.Shutdown();
      return 1;
    }
    std::cerr << "graspd: health (plaintext, no token) on port " << health_port << std::endl;
  }
  // --metrics_address: Prometheus text on GET /metrics, the numbers GetServerStats reports.
  std::unique_ptr<graspd::server::MetricsHttpServer> metrics_server;
  if (const std::string address = absl::GetFlag(FLAGS_metrics_address); !address.empty()) {
    absl::StatusOr<std::unique_ptr<graspd::server::MetricsHttpServer>> started =
        graspd::server::MetricsHttpServer::Start(
            {.address = address,
             .path = "/metrics",
             .content_type = graspd::server::kPrometheusContentType,
             .body = [&service] {
               graspd::v1::GetServerStatsResponse stats;
               service.CollectStats(&stats);
               return graspd::server::RenderPrometheusMetrics(stats);
             }});
    const std::string metrics_port_file = absl::GetFlag(FLAGS_metrics_port_file);
    if (!started.ok() ||
        (!metrics_port_file.empty() && !WritePortFile(metrics_port_file, (*started)->port()))) {
      std::cerr << "graspd: "
                << (started.ok()
                        ? absl::StrCat("--metrics_port_file: cannot write ", metrics_port_file)
                        : absl::StrCat("--metrics_address: ", started.status().message()))
                << "\n";
      server->Shutdown();
      if (health_server != nullptr) health_server->Shutdown();
      pool.Shutdown();
      return 1;
    }
    metrics_server = std::move(*started);
    std::cerr << "graspd: metrics (Prometheus, plaintext HTTP, no token) on port "
              << metrics_server->port() << " path /metrics" << std::endl;
  }
  // Last, once every port listens: whoever waits for the file may then use them all.
  const std::string port_file = absl::GetFlag(FLAGS_port_file);
  if (!port_file.empty() && !WritePortFile(port_file, port)) {
    std::cerr << "graspd: cannot write " << port_file << "\n";
    if (metrics_server != nullptr) metrics_server->Stop();
    server->Shutdown();
    if (health_server != nullptr) health_server->Shutdown();
    pool.Shutdown();
    return 1;
  }
  // Probes may ask for the whole server ("") or for the service by name.
  for (grpc::Server* s : {server.get(), health_server.get()}) {
    grpc::HealthCheckServiceInterface* health = s != nullptr ? s->GetHealthCheckService() : nullptr;
    if (health != nullptr) {
      health->SetServingStatus(graspd::v1::GraspPlanner::service_full_name(), true);
    }
  }
  std::cerr << "graspd listening on port " << port << " (" << pool.threads() << " workers, "
            << security.description
            << (security.auth != nullptr
                    ? absl::StrCat(", bearer token required: ", security.auth->size(), " accepted")
                    : "")
            << ")" << std::endl;
  if (security.auth != nullptr && security.description == "plaintext") {
    std::cerr << "graspd: warning: bearer tokens travel unencrypted without --tls_cert_file "
                 "(fine only behind a TLS-terminating proxy or on a trusted network)"
              << std::endl;
  }

  // The periodic stats line, until the server has stopped.
  absl::Notification stop_stats_log;
  std::thread stats_log_thread([&] {
    const int period = absl::GetFlag(FLAGS_stats_log_seconds);
    if (period <= 0) return;
    while (!stop_stats_log.WaitForNotificationWithTimeout(absl::Seconds(period))) {
      graspd::v1::GetServerStatsResponse stats;
      service.CollectStats(&stats);
      std::cerr << graspd::server::FormatStatsLine(stats) << std::endl;
    }
  });

  std::thread signal_thread([&] {
    int signal_number = 0;
    sigwait(&signals, &signal_number);
    std::cerr << "graspd: signal " << signal_number << ", draining" << std::endl;
    for (grpc::Server* s : {server.get(), health_server.get()}) {
      grpc::HealthCheckServiceInterface* health =
          s != nullptr ? s->GetHealthCheckService() : nullptr;
      if (health != nullptr) health->Shutdown();  // NOT_SERVING while draining
    }
    // Drain: new calls are refused (UNAVAILABLE) while the ones in flight run on, for up to
    // --grace_seconds; then Shutdown cancels whatever is left and closes the connections at
    // once (Shutdown with a later deadline would also wait for idle clients to answer
    // gRPC's graceful-GOAWAY ping, seconds per idle channel).
    const auto drain_start = std::chrono::steady_clock::now();
    service.drain().StartDraining();
    const bool idle = service.drain().WaitUntilIdle(
        absl::Now() + absl::Seconds(absl::GetFlag(FLAGS_grace_seconds)));
    const int64_t cancelled = service.drain().in_flight();
    if (!idle) {
      // Stop the plans still running (within one hill-climbing step) so that they end with
      // UNAVAILABLE "retry" of our own; Shutdown then cancels whatever is left.
      service.drain().CutOff();
      service.drain().WaitUntilIdle(absl::Now() + absl::Seconds(2));
    }
    server->Shutdown(std::chrono::system_clock::now());
    std::cerr
        << "graspd: drained in "
        << std::chrono::duration<double>(std::chrono::steady_clock::now() - drain_start).count()
        << " s" << (idle ? "" : absl::StrCat(", cancelled ", cancelled, " calls still running"))
        << std::endl;
  });
  server->Wait();
  signal_thread.join();
  if (metrics_server != nullptr) metrics_server->Stop();  // its callback reads the service
  if (health_server != nullptr) health_server->Shutdown(std::chrono::system_clock::now());
  stop_stats_log.Notify();
  stats_log_thread.join();
  pool.Shutdown();
  server.reset();  // before the service it serves
  std::cerr << "graspd: stopped" << std::endl;
  return 0;
}
