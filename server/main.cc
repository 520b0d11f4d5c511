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
// their own, also without calls, as often as every kMinClientPingIntervalMs (10 s,
// server/graspd_server.cc); faster pings are answered with GOAWAY(too_many_pings) after gRPC's
// default two strikes.
//
// main() only reads and checks the flags (and the files they name); the server itself is
// server/graspd_server.h.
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
#include "grpcpp/security/server_credentials.h"
#include "server/graspd_server.h"
#include "server/listen_address.h"
#include "server/mesh_store.h"
#include "server/metrics_http_server.h"
#include "server/redis_blob_store.h"
#include "server/security.h"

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
  std::vector<std::string> tokens;                       // bearer tokens; empty: none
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
  security.tokens = std::move(tokens);
  return security;
}

// Every value was range-checked by FlagErrors.
graspd::server::GraspdServerOptions ServerOptions(Security security) {
  graspd::server::GraspdServerOptions options{
      .address = absl::GetFlag(FLAGS_address),
      .workers = absl::GetFlag(FLAGS_workers),
      .queue = static_cast<size_t>(absl::GetFlag(FLAGS_queue)),
      .cache_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_cache_bytes)),
      .mesh_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_mesh_bytes)),
      .max_upload_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_max_upload_bytes)),
      .max_inline_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_max_inline_bytes)),
      .max_faces = absl::GetFlag(FLAGS_max_faces),
      .stats_log_seconds = absl::GetFlag(FLAGS_stats_log_seconds),
      .credentials = std::move(security.credentials),
      .security_description = std::move(security.description),
      .auth_tokens = std::move(security.tokens),
      .health_address = absl::GetFlag(FLAGS_health_address),
      .metrics_address = absl::GetFlag(FLAGS_metrics_address),
      .metrics_port_file = absl::GetFlag(FLAGS_metrics_port_file),
      .port_file = absl::GetFlag(FLAGS_port_file),
      .max_concurrent_streams = absl::GetFlag(FLAGS_max_concurrent_streams),
      .keepalive_seconds = absl::GetFlag(FLAGS_keepalive_seconds),
      .keepalive_timeout_seconds = absl::GetFlag(FLAGS_keepalive_timeout_seconds),
      .max_connection_idle_seconds = absl::GetFlag(FLAGS_max_connection_idle_seconds)};
  if (const std::string address = absl::GetFlag(FLAGS_redis); !address.empty()) {
    graspd::server::RedisBlobStoreOptions redis = *graspd::server::ParseRedisAddress(address);
    const std::chrono::milliseconds timeout(absl::GetFlag(FLAGS_redis_timeout_ms));
    redis.connect_timeout = timeout;
    redis.command_timeout = timeout;
    redis.ttl = std::chrono::seconds(absl::GetFlag(FLAGS_redis_ttl_seconds));
    redis.max_entry_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_redis_max_entry_bytes));
    redis.pool_size = static_cast<size_t>(absl::GetFlag(FLAGS_workers));
    options.redis = std::move(redis);
  }
  return options;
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

  absl::StatusOr<std::unique_ptr<graspd::server::GraspdServer>> server =
      graspd::server::GraspdServer::Start(ServerOptions(std::move(security)));
  if (!server.ok()) {
    std::cerr << "graspd: " << server.status().message() << "\n";
    return 1;
  }
  std::thread signal_thread([&] {
    int signal_number = 0;
    sigwait(&signals, &signal_number);
    std::cerr << "graspd: signal " << signal_number << ", draining" << std::endl;
    (*server)->Drain(absl::GetFlag(FLAGS_grace_seconds));
  });
  (*server)->Wait();
  signal_thread.join();
  server->reset();
  std::cerr << "graspd: stopped" << std::endl;
  return 0;
}
