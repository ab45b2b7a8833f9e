#pragma once
// Work handed from Cyclone's receive threads to a thread of the program's own: a receive callback must return at
// once (it blocks every reader of the participant), and the node layer is not called from two threads at a time.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>

namespace artvs::ros2 {

class JobQueue {
 public:
  using Job = std::function<void()>;
  void push(Job job) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      jobs_.push_back(std::move(job));
    }
    cv_.notify_one();
  }
  // The jobs waiting now, after up to `wait` for the first one; none once closed.
  std::deque<Job> take(std::chrono::steady_clock::duration wait) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, wait, [this] { return closed_ || !jobs_.empty(); });
    std::deque<Job> out;
    if (!closed_) out.swap(jobs_);
    return out;
  }
  void close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    cv_.notify_all();
  }
  bool closed() {
    std::lock_guard<std::mutex> lock(mutex_);
    return closed_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool closed_ = false;
};

}  // namespace artvs::ros2
