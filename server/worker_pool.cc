#include "server/worker_pool.h"

#include <atomic>
#include <cstdio>
#include <exception>
#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"

namespace graspd::server {
namespace {

void LogToStderr(absl::string_view message) {
  std::fprintf(stderr, "graspd: %.*s\n", static_cast<int>(message.size()), message.data());
}

// Runs `task`; an exception (which tasks must not throw) is reported, never propagated.
// Returns false if the task threw.
bool RunGuarded(const std::function<void()>& task,
                const std::function<void(absl::string_view)>& report) {
  try {
    task();
    return true;
  } catch (const std::exception& e) {
    report(
        absl::StrCat("worker task threw an exception (a bug; tasks must not throw): ", e.what()));
  } catch (...) {
    report("worker task threw a non-standard exception (a bug; tasks must not throw)");
  }
  return false;
}

// The pool task running on this thread, if any, and whether it released its worker early.
struct CurrentTask {
  WorkerPool* pool = nullptr;
  bool released = false;
};
thread_local CurrentTask current_task;

}  // namespace

void WorkerPool::ReleaseCurrentWorker() {
  if (current_task.pool != nullptr) current_task.pool->Release(&current_task.released);
}

void WorkerPool::Release(bool* released) {
  absl::MutexLock lock(&mu_);
  if (*released) return;
  *released = true;
  --active_;
}

WorkerPool::WorkerPool(WorkerPoolOptions options)
    : queue_capacity_(options.queue_capacity),
      on_task_exception_(options.on_task_exception
                             ? std::move(options.on_task_exception)
                             : std::function<void(absl::string_view)>(LogToStderr)),
      threads_(options.threads < 1 ? 1 : options.threads) {
  workers_.reserve(threads_);
  for (int i = 0; i < threads_; ++i) workers_.emplace_back([this] { WorkerLoop(); });
}

WorkerPool::~WorkerPool() { Shutdown(); }

bool WorkerPool::HasIdleWorkerLocked() const {
  return queue_.size() + static_cast<size_t>(active_) < static_cast<size_t>(threads_);
}

absl::Status WorkerPool::TrySubmit(std::function<void()> task) {
  absl::MutexLock lock(&mu_);
  if (shutting_down_) {
    return absl::UnavailableError(
        "the server is shutting down and accepts no new work; retry against another server");
  }
  if (queue_.size() + static_cast<size_t>(active_) >= threads_ + queue_capacity_) {
    ++rejected_;
    return absl::ResourceExhaustedError(absl::StrCat(
        "the worker queue is full (all ", threads_, " workers busy, ", queue_capacity_,
        " requests waiting, its capacity); retry after a short delay (e.g. 100 ms, with "
        "backoff)"));
  }
  queue_.push_back(std::move(task));
  return absl::OkStatus();
}

bool WorkerPool::TrySubmitIfIdle(std::function<void()> task) {
  absl::MutexLock lock(&mu_);
  if (shutting_down_ || !HasIdleWorkerLocked()) return false;
  queue_.push_back(std::move(task));
  return true;
}

void WorkerPool::Shutdown() {
  {
    absl::MutexLock lock(&mu_);
    shutting_down_ = true;
  }
  absl::MutexLock join_lock(&join_mu_);
  for (std::thread& worker : workers_) {
    if (worker.joinable()) worker.join();
  }
}

bool WorkerPool::HasWaitingWork() const {
  absl::MutexLock lock(&mu_);
  return !queue_.empty();
}

WorkerPoolStats WorkerPool::stats() const {
  absl::MutexLock lock(&mu_);
  return {.threads = threads_,
          .queue_capacity = queue_capacity_,
          .queued = queue_.size(),
          .active = active_,
          .completed = completed_,
          .rejected = rejected_,
          .exceptions = exceptions_,
          .shutting_down = shutting_down_};
}

void WorkerPool::WorkerLoop() {
  auto has_work_or_stopping = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return !queue_.empty() || shutting_down_;
  };
  for (;;) {
    std::function<void()> task;
    {
      absl::MutexLock lock(&mu_);
      mu_.Await(absl::Condition(&has_work_or_stopping));
      if (queue_.empty()) return;  // shutting down and drained
      task = std::move(queue_.front());
      queue_.pop_front();
      ++active_;
    }
    current_task = {.pool = this, .released = false};
    const bool ok = RunGuarded(task, on_task_exception_);
    task = nullptr;  // release what it captured before counting it finished
    const bool released = current_task.released;
    current_task = {};
    absl::MutexLock lock(&mu_);
    if (!released) --active_;
    ++completed_;
    if (!ok) ++exceptions_;
  }
}

void PoolExecutor::RunAll(std::vector<std::function<void()>> tasks) {
  struct State {
    std::vector<std::function<void()>> tasks;
    size_t n = 0;
    std::atomic<size_t> next{0};
    std::atomic<size_t> unstarted{0};  // helper tasks submitted that have not begun
    absl::Mutex mu;
    size_t finished ABSL_GUARDED_BY(mu) = 0;
  };
  auto state = std::make_shared<State>();
  state->n = tasks.size();
  state->tasks = std::move(tasks);
  WorkerPool* const pool = pool_;
  // Claims and runs one task; false when none is left.
  auto run_one = [](State& s) {
    const size_t i = s.next.fetch_add(1);
    if (i >= s.n) return false;
    RunGuarded(s.tasks[i], LogToStderr);
    absl::MutexLock lock(&s.mu);
    ++s.finished;
    return true;
  };
  // A helper claims tasks until none is left, or until other work waits for a worker: then it
  // gives its worker back after the task it is running, so that a request arriving behind this
  // one waits for one task, not for all of them. (A helper that starts after the caller took
  // every task returns at once without touching them.)
  auto help = [pool, run_one](State& s) {
    s.unstarted.fetch_sub(1);
    while (run_one(s) && !pool->HasWaitingWork()) {
    }
  };
  // Asks idle workers to help, up to one per unclaimed task beyond the caller's. Only helpers
  // that have not started yet will take an unclaimed task next: one that has started is busy
  // with its own (counting it too left a task waiting for a busy helper when the helper started
  // before the caller looked again).
  auto recruit = [pool, help, state] {
    for (;;) {
      const size_t claimed = state->next.load();
      const size_t left = claimed < state->n ? state->n - claimed : 0;
      if (left <= state->unstarted.load() + 1) return;
      state->unstarted.fetch_add(1);
      if (!pool->TrySubmitIfIdle([state, help] { help(*state); })) {
        state->unstarted.fetch_sub(1);
        return;
      }
    }
  };
  // The caller runs tasks too, and between them hands workers that became idle (a helper gave
  // its worker to another request, which has finished) back to this request.
  recruit();
  while (run_one(*state)) recruit();
  {
    // Every task is claimed; wait for the ones helpers are running (never for queued ones).
    absl::MutexLock lock(&state->mu);
    state->mu.Await(absl::Condition(
        +[](State* s) ABSL_EXCLUSIVE_LOCKS_REQUIRED(s->mu) { return s->finished == s->n; },
        state.get()));
  }
  state->tasks.clear();  // no one reads them any more; release captures on this thread
}

}  // namespace graspd::server
