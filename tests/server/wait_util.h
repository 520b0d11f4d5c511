// Bounded waiting for the concurrency tests: every wait ends by itself.
#pragma once

#include <chrono>
#include <functional>
#include <thread>

namespace graspd::server::testing {

// How long a test waits for something that should happen at once before failing.
constexpr std::chrono::seconds kWaitTimeout{20};

// Polls `condition` until it holds (true) or `timeout` passes (false).
inline bool WaitUntil(const std::function<bool()>& condition,
                      std::chrono::milliseconds timeout = kWaitTimeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

}  // namespace graspd::server::testing
