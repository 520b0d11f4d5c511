#include "core/search/executor.h"

#include <atomic>
#include <thread>

namespace graspd {

void InlineExecutor::RunAll(std::vector<std::function<void()>> tasks) {
  for (auto& task : tasks) task();
}

void ThreadExecutor::RunAll(std::vector<std::function<void()>> tasks) {
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i = next++; i < tasks.size(); i = next++) tasks[i]();
  };
  std::vector<std::thread> helpers;
  const size_t extra =
      std::min(tasks.size(), static_cast<size_t>(threads_)) - (tasks.empty() ? 0 : 1);
  for (size_t t = 0; t < extra; ++t) helpers.emplace_back(worker);
  worker();
  for (auto& h : helpers) h.join();
}

}  // namespace graspd
