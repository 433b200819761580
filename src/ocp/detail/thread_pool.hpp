#pragma once
// A fixed pool of worker threads for the shooting intervals. run() hands out task indices
// dynamically; each task writes only its own output slots and reductions are done afterwards
// in task order, so results do not depend on the number of threads or the scheduling.
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace longjump::ocp::detail {

class ThreadPool {
 public:
  /// threads >= 1; thread 0 is the caller of run().
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  /// Calls fn(task, thread) for task = 0..numTasks-1 and waits. If tasks throw, the exception
  /// of the lowest task index is rethrown after all tasks have finished.
  void run(int numTasks, const std::function<void(int task, int thread)>& fn);

 private:
  void workerLoop(int thread);
  void work(int thread);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(int, int)>* fn_ = nullptr;
  int numTasks_ = 0;
  int next_ = 0;
  int active_ = 0;
  long generation_ = 0;
  bool stop_ = false;
  std::vector<std::pair<int, std::exception_ptr>> errors_;
};

}  // namespace longjump::ocp::detail
