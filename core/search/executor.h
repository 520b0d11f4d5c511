// Where independent runs execute. The library never starts threads behind a caller's back:
// the CLI uses ThreadExecutor, the service passes its own worker pool.
#pragma once

#include <functional>
#include <vector>

namespace graspd {

class Executor {
 public:
  virtual ~Executor() = default;
  // Runs every task (possibly concurrently) and returns when all have finished. Tasks do not
  // throw.
  virtual void RunAll(std::vector<std::function<void()>> tasks) = 0;
};

// Runs tasks one after another on the calling thread.
class InlineExecutor final : public Executor {
 public:
  void RunAll(std::vector<std::function<void()>> tasks) override;
};

// Runs tasks on up to `threads` short-lived std::threads (the calling thread is one of them).
class ThreadExecutor final : public Executor {
 public:
  explicit ThreadExecutor(int threads) : threads_(threads < 1 ? 1 : threads) {}
  void RunAll(std::vector<std::function<void()>> tasks) override;

 private:
  int threads_;
};

}  // namespace graspd
