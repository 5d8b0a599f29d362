#pragma once
// A fixed pool of worker threads behind a bounded queue: a job that does not fit is refused
// at once (the caller answers 503), never queued without bound.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace vmcs::service {

/// Thread-safety rule: every method may be called from any thread; jobs run on the pool's
/// threads and must not throw (they report their own errors).
class JobQueue {
 public:
  JobQueue(int workers, std::size_t capacity) : capacity_(capacity) {
    for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
  }
  ~JobQueue() { shutdown(); }
  JobQueue(const JobQueue&) = delete;
  JobQueue& operator=(const JobQueue&) = delete;

  /// Queues @p job; false when the queue is full or shut down.
  [[nodiscard]] bool trySubmit(std::function<void()> job) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_ || jobs_.size() >= capacity_) return false;
      jobs_.push_back(std::move(job));
    }
    wake_.notify_one();
    return true;
  }
  /// Jobs waiting for a worker (not those running).
  [[nodiscard]] std::size_t depth() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return jobs_.size();
  }
  /// Jobs running now.
  [[nodiscard]] std::size_t running() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return running_;
  }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  [[nodiscard]] std::size_t workers() const { return threads_.size(); }
  /// Runs what is queued, refuses new jobs, joins the workers. Idempotent.
  void shutdown() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    for (auto& t : threads_)
      if (t.joinable()) t.join();
  }

 private:
  void work() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
        if (jobs_.empty()) return;  // stopping and drained
        job = std::move(jobs_.front());
        jobs_.pop_front();
        ++running_;
      }
      job();
      const std::lock_guard<std::mutex> lock(mutex_);
      --running_;
    }
  }

  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  std::size_t running_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace vmcs::service
