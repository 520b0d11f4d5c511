// A small plaintext HTTP/1.1 server (civetweb) that answers GET (and HEAD) of one path with a
// body a callback produces on each request: graspd's Prometheus /metrics endpoint. Every other
// path is 404, every other method on the path 405; civetweb parses the requests (junk gets its
// 400 and the connection closes). Nothing graspd-specific here.
//
//   absl::StatusOr<std::unique_ptr<MetricsHttpServer>> server = MetricsHttpServer::Start(
//       {.address = "127.0.0.1:0", .path = "/metrics", .content_type = "text/plain",
//        .body = [] { return std::string("up 1\n"); }});
//   int port = (*server)->port();  // the bound port (a free one for port 0)
//   ...
//   server->reset();  // stops: waits for the requests being answered, closes the port
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

struct mg_context;
struct mg_connection;

namespace graspd::server {

struct MetricsHttpServerOptions {
  // "HOST:PORT" (HOST an IPv4 address or a name that resolves to one; a bracketed IPv6
  // address only if civetweb was built with IPv6, which Debian 12's is not); PORT 0 picks a
  // free port.
  std::string address;
  std::string path = "/metrics";
  std::string content_type = "text/plain; charset=utf-8";
  // Called on a server thread for every GET/HEAD of `path`, possibly on several at once.
  std::function<std::string()> body;
  int threads = 2;  // requests answered at once
};

class MetricsHttpServer {
 public:
  // What this civetweb cannot listen on whatever the machine: InvalidArgument for an IPv6
  // address when it lacks IPv6 support (for start-up flag checks); OK otherwise.
  static absl::Status CheckAddress(const std::string& address);

  // Listening when it returns; InvalidArgument as CheckAddress, UnavailableError (with
  // civetweb's reason) if it cannot listen.
  static absl::StatusOr<std::unique_ptr<MetricsHttpServer>> Start(MetricsHttpServerOptions options);

  MetricsHttpServer(const MetricsHttpServer&) = delete;
  MetricsHttpServer& operator=(const MetricsHttpServer&) = delete;
  ~MetricsHttpServer();  // Stop()

  // Stops listening and waits for the requests being answered; idempotent.
  void Stop();
  int port() const { return port_; }

 private:
  explicit MetricsHttpServer(MetricsHttpServerOptions options) : options_(std::move(options)) {}
  static int HandleRequest(mg_connection* connection, void* self);

  const MetricsHttpServerOptions options_;
  mg_context* context_ = nullptr;
  int port_ = 0;
};

}  // namespace graspd::server
