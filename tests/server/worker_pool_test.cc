// WorkerPool (bounded queue, shutdown drains) and PoolExecutor (finishes on a full pool).
#include "server/worker_pool.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "gtest/gtest.h"
#include "tests/server/wait_util.h"

namespace graspd::server {
namespace {

using testing::WaitUntil;

// A latch the blocked tasks wait on; bounded so a broken pool fails instead of hanging.
struct Gate {
  absl::Notification open;
  void Wait() { open.WaitForNotificationWithTimeout(absl::Seconds(20)); }
};

// Occupies every worker of `pool` until `gate` opens.
void BlockAllWorkers(WorkerPool& pool, Gate& gate) {
  for (int i = 0; i < pool.threads(); ++i)
    ASSERT_TRUE(pool.TrySubmit([&gate] { gate.Wait(); }).ok());
  ASSERT_TRUE(WaitUntil([&] { return pool.stats().active == pool.threads(); }));
}

TEST(WorkerPoolTest, RunsEveryTask) {
  WorkerPool pool({.threads = 3, .queue_capacity = 100});
  std::atomic<int> ran{0};
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(pool.TrySubmit([&ran] { ++ran; }).ok());
  ASSERT_TRUE(WaitUntil([&] { return ran.load() == 100; }));
  pool.Shutdown();
  EXPECT_EQ(pool.stats().completed, 100);
}

TEST(WorkerPoolTest, RunsTasksConcurrentlyOnAllWorkers) {
  constexpr int kThreads = 3;
  WorkerPool pool({.threads = kThreads, .queue_capacity = 0});
  std::atomic<int> arrived{0};
  std::atomic<int> saw_everyone{0};
  for (int i = 0; i < kThreads; ++i) {
    ASSERT_TRUE(pool.TrySubmit([&] {
                      ++arrived;
                      if (WaitUntil([&] { return arrived.load() == kThreads; })) ++saw_everyone;
                    })
                    .ok());
  }
  pool.Shutdown();
  EXPECT_EQ(saw_everyone.load(), kThreads);
}

TEST(WorkerPoolTest, FullQueueIsResourceExhaustedAtOnce) {
  WorkerPool pool({.threads = 2, .queue_capacity = 3});
  Gate gate;
  BlockAllWorkers(pool, gate);
  std::atomic<int> ran{0};
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(pool.TrySubmit([&ran] { ++ran; }).ok()) << i;
  EXPECT_EQ(pool.stats().queued, 3u);

  const auto start = std::chrono::steady_clock::now();
  const absl::Status full = pool.TrySubmit([&ran] { ++ran; });
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(full.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(full.message().find("full"), absl::string_view::npos) << full;
  EXPECT_NE(full.message().find("3"), absl::string_view::npos) << full;
  EXPECT_NE(full.message().find("retry"), absl::string_view::npos) << full;
  EXPECT_LT(elapsed, std::chrono::seconds(1)) << "must answer at once, not wait for room";
  EXPECT_FALSE(pool.TrySubmitIfIdle([&ran] { ++ran; })) << "no worker is idle";
  EXPECT_EQ(pool.stats().rejected, 1);

  gate.open.Notify();
  pool.Shutdown();
  EXPECT_EQ(ran.load(), 3) << "only the accepted tasks ran";
}

TEST(WorkerPoolTest, ZeroCapacityStillAcceptsWorkForIdleWorkers) {
  WorkerPool pool({.threads = 1, .queue_capacity = 0});
  Gate gate;
  ASSERT_TRUE(pool.TrySubmit([&gate] { gate.Wait(); }).ok());
  EXPECT_EQ(pool.TrySubmit([] {}).code(), absl::StatusCode::kResourceExhausted);
  gate.open.Notify();
  pool.Shutdown();
}

// Issue 13: a task's worker counted as busy until the task returned, after its answer had
// gone out, so with --queue 0 a call sent right after an answer could be refused.
TEST(WorkerPoolTest, ATaskThatReleasesItsWorkerLetsTheNextTaskInWhileItFinishes) {
  WorkerPool pool({.threads = 1, .queue_capacity = 0});
  Gate finishing;
  absl::Notification released;
  std::atomic<bool> second_ran{false};
  ASSERT_TRUE(pool.TrySubmit([&] {
                    WorkerPool::ReleaseCurrentWorker();
                    WorkerPool::ReleaseCurrentWorker();  // a second call changes nothing
                    released.Notify();
                    finishing.Wait();
                  })
                  .ok());
  released.WaitForNotification();
  EXPECT_EQ(pool.stats().active, 0);
  EXPECT_TRUE(pool.TrySubmit([&] { second_ran = true; }).ok());
  EXPECT_EQ(pool.TrySubmit([] {}).code(), absl::StatusCode::kResourceExhausted)
      << "one waiting task fills a pool of one worker and no queue";
  finishing.open.Notify();
  EXPECT_TRUE(WaitUntil([&] { return second_ran.load(); }));
  pool.Shutdown();
  const WorkerPoolStats stats = pool.stats();
  EXPECT_EQ(stats.active, 0);
  EXPECT_EQ(stats.completed, 2);
  WorkerPool::ReleaseCurrentWorker();  // outside a pool task: nothing happens
}

TEST(WorkerPoolTest, ShutdownRejectsNewTasksAndDrainsQueuedOnes) {
  WorkerPool pool({.threads = 1, .queue_capacity = 10});
  Gate gate;
  BlockAllWorkers(pool, gate);
  std::atomic<int> ran{0};
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(pool.TrySubmit([&ran] { ++ran; }).ok());

  std::thread shutdown([&pool] { pool.Shutdown(); });
  ASSERT_TRUE(WaitUntil([&] { return pool.stats().shutting_down; }));
  const absl::Status late = pool.TrySubmit([&ran] { ran += 100; });
  EXPECT_EQ(late.code(), absl::StatusCode::kUnavailable) << late;
  EXPECT_FALSE(pool.TrySubmitIfIdle([&ran] { ran += 100; }));
  EXPECT_EQ(ran.load(), 0) << "queued tasks wait for the blocked worker";

  gate.open.Notify();
  shutdown.join();
  EXPECT_EQ(ran.load(), 5) << "every accepted task ran before Shutdown returned";
  EXPECT_EQ(pool.stats().completed, 6);
  pool.Shutdown();  // idempotent
}

TEST(WorkerPoolTest, ThrowingTaskIsCaughtAndReported) {
  absl::Mutex mu;
  std::vector<std::string> reports;
  WorkerPool pool(
      {.threads = 1, .queue_capacity = 10, .on_task_exception = [&](absl::string_view what) {
         absl::MutexLock lock(&mu);
         reports.emplace_back(what);
       }});
  std::atomic<int> ran{0};
  ASSERT_TRUE(pool.TrySubmit([] { throw std::runtime_error("kaboom"); }).ok());
  ASSERT_TRUE(pool.TrySubmit([&ran] { ++ran; }).ok());
  pool.Shutdown();
  EXPECT_EQ(ran.load(), 1) << "the worker survived the exception";
  EXPECT_EQ(pool.stats().exceptions, 1);
  absl::MutexLock lock(&mu);
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_NE(reports[0].find("kaboom"), std::string::npos);
}

std::vector<std::function<void()>> CountingTasks(int n, std::atomic<int>& ran,
                                                 std::vector<std::thread::id>& ran_on) {
  ran_on.assign(n, std::thread::id());
  std::vector<std::function<void()>> tasks;
  for (int i = 0; i < n; ++i) {
    tasks.push_back([&ran, &ran_on, i] {
      ran_on[i] = std::this_thread::get_id();
      ++ran;
    });
  }
  return tasks;
}

TEST(PoolExecutorTest, RunsAllTasksOnTheCallerWhenThePoolIsSaturated) {
  WorkerPool pool({.threads = 2, .queue_capacity = 4});
  Gate gate;
  BlockAllWorkers(pool, gate);
  PoolExecutor executor(&pool);
  std::atomic<int> ran{0};
  std::vector<std::thread::id> ran_on;
  executor.RunAll(CountingTasks(8, ran, ran_on));  // must return although no worker is free
  EXPECT_EQ(ran.load(), 8);
  for (const std::thread::id id : ran_on) EXPECT_EQ(id, std::this_thread::get_id());
  EXPECT_EQ(pool.stats().queued, 0u) << "helpers must not take queue slots from requests";
  gate.open.Notify();
  pool.Shutdown();
}

TEST(PoolExecutorTest, UsesIdleWorkersInParallel) {
  constexpr int kTasks = 3;
  WorkerPool pool({.threads = kTasks - 1, .queue_capacity = 0});
  PoolExecutor executor(&pool);
  // Many rounds: a helper that starts and claims a task before the caller recruits the next
  // one is a race of microseconds (once seen in CI, where a task then waited 20 s for a busy
  // helper); each round gives it another chance.
  constexpr int kRounds = 200;
  for (int round = 0; round < kRounds; ++round) {
    std::atomic<int> arrived{0};
    std::atomic<int> saw_everyone{0};
    std::vector<std::function<void()>> tasks;
    for (int i = 0; i < kTasks; ++i) {
      // Each task waits for all others: only possible if they run at the same time (the caller
      // plus both workers).
      tasks.push_back([&] {
        ++arrived;
        if (WaitUntil([&] { return arrived.load() == kTasks; })) ++saw_everyone;
      });
    }
    executor.RunAll(std::move(tasks));
    ASSERT_EQ(saw_everyone.load(), kTasks) << "round " << round;
    // The helpers return their workers right after their tasks; wait for that, so the next
    // round finds both idle.
    ASSERT_TRUE(WaitUntil([&] { return pool.stats().active == 0; }));
  }
  pool.Shutdown();
}

TEST(PoolExecutorTest, NestedRunAllFromEveryWorkerFinishes) {
  // Every worker runs a request whose RunAll wants the pool: no deadlock, everything runs.
  constexpr int kWorkers = 2;
  constexpr int kTasksPerRequest = 16;
  WorkerPool pool({.threads = kWorkers, .queue_capacity = 8});
  PoolExecutor executor(&pool);
  std::atomic<int> ran{0};
  std::atomic<int> requests_done{0};
  for (int r = 0; r < kWorkers + 2; ++r) {
    ASSERT_TRUE(pool.TrySubmit([&] {
                      std::vector<std::function<void()>> tasks;
                      for (int i = 0; i < kTasksPerRequest; ++i) {
                        tasks.push_back([&ran] {
                          std::this_thread::sleep_for(std::chrono::microseconds(200));
                          ++ran;
                        });
                      }
                      executor.RunAll(std::move(tasks));
                      ++requests_done;
                    })
                    .ok());
  }
  EXPECT_TRUE(WaitUntil([&] { return requests_done.load() == kWorkers + 2; }));
  pool.Shutdown();
  EXPECT_EQ(ran.load(), (kWorkers + 2) * kTasksPerRequest);
}

// Issue 13: a request's helpers held every worker until all of its tasks were done, so a
// request arriving behind a 10,000-restart plan waited for all 10,000. Now it waits for the
// task a helper is running; once it is done, the big request takes the worker back.
TEST(PoolExecutorTest, AHelperGivesItsWorkerToWaitingWorkAndTakesItBackAfter) {
  constexpr int kTasks = 400;
  WorkerPool pool({.threads = 2, .queue_capacity = 4});
  PoolExecutor executor(&pool);
  std::atomic<int> finished{0};
  std::atomic<int> finished_when_other_ran{-1};
  std::atomic<bool> other_done{false};
  std::thread::id other_thread;
  absl::Mutex mu;
  std::vector<std::thread::id> threads_after_other;  // of big tasks started after it
  std::vector<std::function<void()>> tasks;
  for (int i = 0; i < kTasks; ++i) {
    tasks.push_back([&] {
      const bool after = other_done.load();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      if (after) {
        absl::MutexLock lock(&mu);
        threads_after_other.push_back(std::this_thread::get_id());
      }
      ++finished;
    });
  }
  absl::Notification big_done;
  ASSERT_TRUE(pool.TrySubmit([&] {
                    executor.RunAll(std::move(tasks));
                    big_done.Notify();
                  })
                  .ok());
  // Both workers are on the big request (its caller and one helper) once it has started.
  ASSERT_TRUE(WaitUntil([&] { return finished.load() >= 4 && pool.stats().active == 2; }));
  ASSERT_TRUE(pool.TrySubmit([&] {
                    finished_when_other_ran = finished.load();
                    other_thread = std::this_thread::get_id();
                    other_done = true;
                  })
                  .ok());
  big_done.WaitForNotificationWithTimeout(absl::Seconds(60));
  ASSERT_TRUE(big_done.HasBeenNotified());
  pool.Shutdown();
  EXPECT_EQ(finished.load(), kTasks);
  ASSERT_GE(finished_when_other_ran.load(), 0) << "the waiting task never ran";
  EXPECT_LT(finished_when_other_ran.load(), kTasks / 2)
      << "the waiting task ran only when the big request was (about) done";
  // The worker that ran it went back to the big request.
  absl::MutexLock lock(&mu);
  EXPECT_NE(std::find(threads_after_other.begin(), threads_after_other.end(), other_thread),
            threads_after_other.end())
      << "the big request did not take the freed worker back";
}

TEST(PoolExecutorTest, EmptyAndThrowingTasks) {
  WorkerPool pool({.threads = 2, .queue_capacity = 0});
  PoolExecutor executor(&pool);
  executor.RunAll({});
  std::atomic<int> ran{0};
  executor.RunAll(
      {[] { throw std::runtime_error("task bug"); }, [&ran] { ++ran; }, [&ran] { ++ran; }});
  EXPECT_EQ(ran.load(), 2) << "a throwing task must not stop the others";
  pool.Shutdown();
}

TEST(PoolExecutorTest, RunsInlineAfterShutdown) {
  WorkerPool pool({.threads = 2, .queue_capacity = 0});
  pool.Shutdown();
  PoolExecutor executor(&pool);
  std::atomic<int> ran{0};
  std::vector<std::thread::id> ran_on;
  executor.RunAll(CountingTasks(4, ran, ran_on));
  EXPECT_EQ(ran.load(), 4);
  for (const std::thread::id id : ran_on) EXPECT_EQ(id, std::this_thread::get_id());
}

}  // namespace
}  // namespace graspd::server
