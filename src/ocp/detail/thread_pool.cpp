#include "ocp/detail/thread_pool.hpp"

#include <algorithm>

#include "common/error.hpp"

namespace longjump::ocp::detail {

ThreadPool::ThreadPool(int threads) {
  LONGJUMP_ASSERT(threads >= 1, "thread pool needs at least one thread");
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { workerLoop(t); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::work(int thread) {
  for (;;) {
    int task;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (next_ >= numTasks_) return;
      task = next_++;
    }
    try {
      (*fn_)(task, thread);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      errors_.emplace_back(task, std::current_exception());
    }
  }
}

void ThreadPool::workerLoop(int thread) {
  long seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      ++active_;
    }
    work(thread);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --active_;
    }
    done_.notify_all();
  }
}

void ThreadPool::run(int numTasks, const std::function<void(int, int)>& fn) {
  if (numTasks <= 0) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fn_ = &fn;
    numTasks_ = numTasks;
    next_ = 0;
    errors_.clear();
    ++generation_;
  }
  if (!workers_.empty()) start_.notify_all();
  work(0);
  {
    std::unique_lock<std::mutex> lock(mutex_);
    // All tasks handed out; wait for the workers still running one.
    done_.wait(lock, [&] { return active_ == 0 && next_ >= numTasks_; });
    fn_ = nullptr;
  }
  if (!errors_.empty()) {
    auto first = std::min_element(errors_.begin(), errors_.end(),
                                  [](const auto& a, const auto& b) { return a.first < b.first; });
    std::exception_ptr e = first->second;
    errors_.clear();
    std::rethrow_exception(e);
  }
}

}  // namespace longjump::ocp::detail
