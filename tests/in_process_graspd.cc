#include "tests/in_process_graspd.h"

#include <utility>

#include "absl/strings/str_cat.h"

namespace graspd::testing {

::testing::AssertionResult InProcessGraspd::Start(server::GraspdServerOptions options,
                                                  bool capture_log) {
  if (capture_log) {
    options.request_log = [this](absl::string_view line) {
      absl::MutexLock lock(&log_mu_);
      absl::StrAppend(&log_, line, "\n");
    };
  }
  absl::StatusOr<std::unique_ptr<server::GraspdServer>> started =
      server::GraspdServer::Start(std::move(options));
  if (!started.ok()) return ::testing::AssertionFailure() << started.status();
  server_ = std::move(*started);
  return ::testing::AssertionSuccess();
}

std::string InProcessGraspd::Log() const {
  absl::MutexLock lock(&log_mu_);
  return log_;
}

}  // namespace graspd::testing
