#pragma once
// A few worker threads running queued tasks in order of submission; each task is told
// which worker runs it (0 .. size()-1), so a worker may keep per-thread state such as its
// own Vulkan device. The threads start with the first task.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace longstream::vk {

class TaskPool {
 public:
  explicit TaskPool(size_t threads);  // at least one
  // Drops the tasks not started yet and joins the workers (a running task finishes).
  ~TaskPool();
  TaskPool(const TaskPool&) = delete;
  TaskPool& operator=(const TaskPool&) = delete;

  void submit(std::function<void(size_t worker)> task);  // a task must not throw
  size_t size() const { return size_; }

 private:
  void work(size_t worker);

  const size_t size_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void(size_t)>> queue_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

// Threads for parallel pipeline creation: $LONGSTREAM_PIPELINE_THREADS when set (1 creates
// them one at a time, as before), else the hardware's concurrency, at most 8.
size_t pipeline_thread_count();

}  // namespace longstream::vk
