// The service's own bounded worker pool (long work never runs on a gRPC thread), and an
// Executor that lets one request's restarts use the pool's idle workers.
//
//   WorkerPool pool({.threads = 8, .queue_capacity = 64});
//   absl::Status st = pool.TrySubmit([&] { Solve(...); });  // ResourceExhausted when full
//   ...
//   pool.Shutdown();  // stop accepting, run what is queued, join
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "core/search/executor.h"

namespace graspd::server {

struct WorkerPoolOptions {
  int threads = 1;            // worker threads, >= 1 (the service's default: the core count)
  size_t queue_capacity = 0;  // tasks allowed to wait while every worker is busy
  // Called (on the worker) with a description when a task throws, which tasks must not do.
  // Default: one line on stderr.
  std::function<void(absl::string_view)> on_task_exception;
};

struct WorkerPoolStats {
  int threads = 0;
  size_t queue_capacity = 0;
  size_t queued = 0;       // accepted, not started
  int active = 0;          // running now
  int64_t completed = 0;   // finished (thrown ones included)
  int64_t rejected = 0;    // TrySubmit calls refused because the pool was full
  int64_t exceptions = 0;  // tasks that threw
  bool shutting_down = false;
};

// Thread-safe. At most `threads` tasks run at once, FIFO; at most `threads + queue_capacity`
// are accepted and not finished, i.e. `queue_capacity` may wait while all workers are busy.
// Tasks must not throw; one that does is caught and reported through on_task_exception.
class WorkerPool {
 public:
  explicit WorkerPool(WorkerPoolOptions options);
  // Shutdown().
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Queues `task`, or answers at once without queuing it:
  // - ResourceExhausted if every worker is busy and the queue is full (the message gives the
  //   capacity and says to retry after a short delay);
  // - Unavailable once Shutdown has begun.
  absl::Status TrySubmit(std::function<void()> task);

  // Queues `task` only if a worker is idle to start it now (nothing else is waiting for one);
  // false otherwise or after Shutdown. Never uses queue capacity, so it cannot crowd out
  // TrySubmit callers. For helpers that are optional (see PoolExecutor).
  bool TrySubmitIfIdle(std::function<void()> task);

  // Stops accepting (TrySubmit answers Unavailable), runs every task already accepted, then
  // joins the workers. Idempotent; later calls return at once once the first has finished.
  // @pre not called from one of this pool's own tasks (it would wait for itself).
  void Shutdown();

  // Called by a task about to hand its answer to the network: its worker counts as free from
  // now on (for TrySubmit's capacity and the stats), so that a call the client sends as soon
  // as it has that answer is never refused for a worker that is only finishing. The rest of
  // the task must be short. No effect outside a pool task, or when called again.
  static void ReleaseCurrentWorker();

  // True when a task waits for a worker (accepted, not started). Cheap: a helper checks it
  // between tasks to give its worker back.
  bool HasWaitingWork() const;

  WorkerPoolStats stats() const;
  int threads() const { return static_cast<int>(workers_.size()); }

 private:
  void WorkerLoop();
  void Release(bool* released);
  bool HasIdleWorkerLocked() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const size_t queue_capacity_;
  const std::function<void(absl::string_view)> on_task_exception_;
  int threads_ = 0;  // constant after construction

  mutable absl::Mutex mu_;
  std::deque<std::function<void()>> queue_ ABSL_GUARDED_BY(mu_);
  int active_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t completed_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t rejected_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t exceptions_ ABSL_GUARDED_BY(mu_) = 0;
  bool shutting_down_ ABSL_GUARDED_BY(mu_) = false;

  absl::Mutex join_mu_;  // serialises Shutdown's join
  std::vector<std::thread> workers_;
};

// A graspd::Executor for one request: RunAll hands tasks to the pool's idle workers and runs
// the rest on the calling thread, which also takes over tasks no worker has started. So a
// request's restarts run in parallel when the pool has room, and RunAll always finishes even
// when the pool is saturated (or the caller is itself a pool worker): it never waits for a
// task that is only queued, only for tasks already running.
// Fair to other requests: a helping worker gives itself back as soon as its current task is
// done when other work waits for a worker (a request queued behind a 10,000-restart plan waits
// for one restart, not 10,000), and the caller takes idle workers back between its tasks.
// Thread-safe; one instance may serve several concurrent RunAll calls.
class PoolExecutor final : public Executor {
 public:
  // `pool` must outlive this executor.
  explicit PoolExecutor(WorkerPool* pool) : pool_(pool) {}

  // Returns when every task has run. Tasks must not throw (one that does is caught and
  // reported on stderr, so the rest still run and RunAll still returns).
  void RunAll(std::vector<std::function<void()>> tasks) override;

 private:
  WorkerPool* pool_;
};

}  // namespace graspd::server
