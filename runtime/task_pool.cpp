#include "runtime/task_pool.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>

namespace longstream::vk {

TaskPool::TaskPool(size_t threads) : size_(std::max<size_t>(1, threads)) {}

TaskPool::~TaskPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    queue_.clear();
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
}

void TaskPool::submit(std::function<void(size_t)> task) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(task));
    if (threads_.empty())
      for (size_t w = 0; w < size_; ++w) threads_.emplace_back([this, w] { work(w); });
  }
  wake_.notify_one();
}

void TaskPool::work(size_t worker) {
  for (;;) {
    std::function<void(size_t)> task;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      task = std::move(queue_.front());
      queue_.pop_front();
    }
    task(worker);
  }
}

size_t pipeline_thread_count() {
  if (const char* v = std::getenv("LONGSTREAM_PIPELINE_THREADS"); v && *v) {
    const long n = std::strtol(v, nullptr, 10);
    if (n >= 1) return static_cast<size_t>(std::min<long>(n, 64));
  }
  return std::clamp<size_t>(std::thread::hardware_concurrency(), 1, 8);
}

}  // namespace longstream::vk
