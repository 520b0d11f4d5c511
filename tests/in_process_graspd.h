// graspd started in the test's own process through the server library (server/graspd_server.h)
// on a free 127.0.0.1 port: for integration tests that are about calls, not about the process
// (those use graspd_process.h). Stopped, with no grace, when the object goes away.
//
//   InProcessGraspd server;
//   ASSERT_TRUE(server.Start({.address = "127.0.0.1:0", .workers = 2}));
//   graspd::client::GraspdClient client(server.address());
#pragma once

#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "gtest/gtest.h"
#include "server/graspd_server.h"

namespace graspd::testing {

class InProcessGraspd {
 public:
  // A free port and 2 workers; graspd's defaults otherwise.
  static server::GraspdServerOptions DefaultOptions() {
    return {.address = "127.0.0.1:0", .workers = 2};
  }

  InProcessGraspd() = default;
  InProcessGraspd(const InProcessGraspd&) = delete;
  InProcessGraspd& operator=(const InProcessGraspd&) = delete;

  // Starts the server (options.address should be "127.0.0.1:0"). With `capture_log` its
  // request log is kept for Log() instead of going to the test's stderr.
  ::testing::AssertionResult Start(server::GraspdServerOptions options = DefaultOptions(),
                                   bool capture_log = false);

  int port() const { return server_->port(); }
  std::string address() const { return "127.0.0.1:" + std::to_string(port()); }
  server::GraspdServer& server() { return *server_; }
  // The request log so far (Start with capture_log). Every line of a request is written
  // before the request's status is sent.
  std::string Log() const;

 private:
  mutable absl::Mutex log_mu_;
  std::string log_ ABSL_GUARDED_BY(log_mu_);
  std::unique_ptr<server::GraspdServer> server_;  // after the log it writes to
};

}  // namespace graspd::testing
