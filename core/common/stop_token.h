// Cooperative cancellation for long solver runs: a flag plus an optional deadline.
#pragma once

#include <atomic>
#include <chrono>
#include <optional>

namespace graspd {

// Thread-safe: one thread (e.g. a gRPC reactor's OnCancel) calls RequestStop() while the
// solver polls StopRequested() between hill-climbing steps.
class StopToken {
 public:
  using Clock = std::chrono::steady_clock;

  StopToken() = default;
  explicit StopToken(Clock::time_point deadline) : deadline_(deadline) {}
  // Stops when `parent` (may be null; must outlive this token) does, or at `deadline`.
  StopToken(const StopToken* parent, std::optional<Clock::time_point> deadline)
      : parent_(parent), deadline_(deadline) {}

  void RequestStop() { stopped_.store(true, std::memory_order_relaxed); }
  void SetDeadline(Clock::time_point deadline) { deadline_ = deadline; }

  // True once RequestStop() was called or the deadline has passed.
  bool StopRequested() const {
    if (stopped_.load(std::memory_order_relaxed)) return true;
    if (parent_ != nullptr && parent_->StopRequested()) return true;
    return deadline_.has_value() && Clock::now() >= *deadline_;
  }
  // True if the stop came from the deadline rather than RequestStop().
  bool DeadlinePassed() const { return deadline_.has_value() && Clock::now() >= *deadline_; }

 private:
  std::atomic<bool> stopped_{false};
  const StopToken* parent_ = nullptr;
  std::optional<Clock::time_point> deadline_;
};

}  // namespace graspd
