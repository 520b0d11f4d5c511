#include "server/metrics_http_server.h"

#include <civetweb.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace graspd::server {
namespace {

// Headers every answer carries; the body (if any) follows with Content-Length.
void SendHeaders(mg_connection* connection, int status, const char* content_type,
                 size_t content_length) {
  mg_response_header_start(connection, status);
  mg_response_header_add(connection, "Content-Type", content_type, -1);
  const std::string length = absl::StrCat(content_length);
  mg_response_header_add(connection, "Content-Length", length.c_str(), -1);
  mg_response_header_add(connection, "Cache-Control", "no-store", -1);
  if (status == 405) mg_response_header_add(connection, "Allow", "GET, HEAD", -1);
  mg_response_header_send(connection);
}

// Answers with `status` and `body`; no body for HEAD. Returns the HTTP status (civetweb: the
// request was handled).
int Reply(mg_connection* connection, bool head, int status, const char* content_type,
          const std::string& body) {
  SendHeaders(connection, status, content_type, body.size());
  if (!head && !body.empty()) mg_write(connection, body.data(), body.size());
  return status;
}

// Opens and closes one TCP connection to the listener at `address` (HOST:PORT as configured)
// on `port`: a wildcard host is reached on loopback. Best effort, errors ignored.
void Knock(const std::string& address, int port) {
  std::string host = address.substr(0, address.rfind(':'));
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  if (host.empty() || host == "0.0.0.0") host = "127.0.0.1";
  if (host == "::") host = "::1";
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_NUMERICSERV;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0) return;
  for (const addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    const bool connected = connect(fd, a->ai_addr, a->ai_addrlen) == 0;
    close(fd);
    if (connected) break;
  }
  freeaddrinfo(found);
}

}  // namespace

absl::Status MetricsHttpServer::CheckAddress(const std::string& address) {
  if (!address.empty() && address.front() == '[' && mg_check_feature(MG_FEATURES_IPV6) == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("\"", address,
                     "\" is an IPv6 address, and this civetweb library was built without IPv6: "
                     "give an IPv4 address, e.g. 0.0.0.0:9090"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<MetricsHttpServer>> MetricsHttpServer::Start(
    MetricsHttpServerOptions options) {
  if (options.address.empty()) return absl::InvalidArgumentError("no address to listen on");
  if (!options.body) return absl::InvalidArgumentError("no body callback");
  if (absl::Status s = CheckAddress(options.address); !s.ok()) return s;
  static std::once_flag library_once;
  std::call_once(library_once, [] { mg_init_library(0); });

  std::unique_ptr<MetricsHttpServer> server(new MetricsHttpServer(std::move(options)));
  const std::string threads =
      absl::StrCat(server->options_.threads < 1 ? 1 : server->options_.threads);
  const char* config[] = {"listening_ports",
                          server->options_.address.c_str(),
                          "num_threads",
                          threads.c_str(),
                          "request_timeout_ms",
                          "10000",
                          "enable_keep_alive",
                          "yes",
                          "keep_alive_timeout_ms",
                          "10000",
                          nullptr};
  mg_callbacks callbacks;
  std::memset(&callbacks, 0, sizeof(callbacks));
  // civetweb's own log lines (a client that went away, a bad request) would go to stderr
  // unformatted; they carry nothing an operator must act on.
  callbacks.log_message = [](const mg_connection*, const char*) { return 1; };
  mg_init_data init{
      .callbacks = &callbacks, .user_data = server.get(), .configuration_options = config};
  char error_text[256] = "";
  unsigned error_code = 0;
  mg_error_data error{
      .code = &error_code, .text = error_text, .text_buffer_size = sizeof(error_text)};
  server->context_ = mg_start2(&init, &error);
  if (server->context_ == nullptr) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", server->options_.address, ": ",
                     error_text[0] != '\0' ? error_text : "civetweb failed to start"));
  }
  mg_set_request_handler(server->context_, "/", &MetricsHttpServer::HandleRequest, server.get());
  mg_server_port ports[4];
  std::memset(ports, 0, sizeof(ports));
  const int n = mg_get_server_ports(server->context_, 4, ports);
  if (n < 1 || ports[0].port <= 0) {
    server->Stop();
    return absl::UnavailableError(
        absl::StrCat("listening on ", server->options_.address, " but its port is unknown"));
  }
  server->port_ = ports[0].port;
  return server;
}

MetricsHttpServer::~MetricsHttpServer() { Stop(); }

void MetricsHttpServer::Stop() {
  if (context_ == nullptr) return;
  // civetweb's master thread sees the stop flag only when its poll of the listening socket
  // returns, which times out every 2 s: mg_stop alone takes up to 2 s. A connection wakes the
  // poll, so knock until mg_stop is done (a knock before the flag is set is answered as an
  // empty request; the next one comes 20 ms later). Bounded: after 5 s, just wait.
  std::atomic<bool> stopped{false};
  std::thread stopper([this, &stopped] {
    mg_stop(context_);
    stopped.store(true);
  });
  for (int i = 0; i < 250 && !stopped.load(); ++i) {
    Knock(options_.address, port_);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  stopper.join();
  context_ = nullptr;
}

int MetricsHttpServer::HandleRequest(mg_connection* connection, void* self_pointer) {
  const auto& self = *static_cast<const MetricsHttpServer*>(self_pointer);
  const mg_request_info* request = mg_get_request_info(connection);
  const char* plain = "text/plain; charset=utf-8";
  if (request == nullptr || request->request_method == nullptr || request->local_uri == nullptr) {
    return Reply(connection, false, 400, plain, "bad request\n");
  }
  const bool head = std::strcmp(request->request_method, "HEAD") == 0;
  if (self.options_.path != request->local_uri) {
    return Reply(connection, head, 404, plain,
                 absl::StrCat("not found: the only path here is ", self.options_.path, "\n"));
  }
  if (!head && std::strcmp(request->request_method, "GET") != 0) {
    return Reply(connection, false, 405, plain,
                 absl::StrCat("method not allowed: ", self.options_.path, " takes GET\n"));
  }
  std::string body;
  try {
    body = self.options_.body();
  } catch (const std::exception& e) {
    return Reply(connection, head, 500, plain, absl::StrCat("internal error: ", e.what(), "\n"));
  }
  return Reply(connection, head, 200, self.options_.content_type.c_str(), body);
}

}  // namespace graspd::server
