// One worker thread fed by a queue, so that a slow job (a restoration, a rendering) never runs
// on a ROS callback thread, with the policy for a job that comes while the worker is busy:
//   Queue  it waits; beyond `capacity` waiting jobs the oldest waiting one is dropped;
//   Drop   it is dropped.
// push() says what happened (and hands back a dropped job), so the caller can warn and count:
// no job is lost silently. ROS-free.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

namespace erfinv_stage {

enum class BusyPolicy { Queue, Drop };

template <class Job>
class WorkQueue {
 public:
  struct Options {
    BusyPolicy policy = BusyPolicy::Queue;
    std::size_t capacity = std::numeric_limits<std::size_t>::max();  // waiting jobs (>= 1)
    std::function<void()> on_start;  // run first on the worker thread (its scheduling, say)
  };
  enum class Outcome {
    Started,        // the worker was idle: it runs the job now
    Queued,         // the worker was busy: the job waits
    DroppedNew,     // Drop policy and the worker busy: this job is dropped
    DroppedOldest,  // Queue policy at capacity: the oldest waiting job is dropped, this one waits
  };
  struct Pushed {
    Outcome outcome = Outcome::Started;
    std::size_t waiting = 0;    // jobs waiting after the push (not the running one)
    std::optional<Job> dropped; // the job dropped (the new one or the oldest waiting)
  };
  struct Stats {
    std::size_t received = 0, dropped = 0, finished = 0;
    std::size_t waiting = 0;  // not yet started
    bool busy = false;        // a job is running
  };

  WorkQueue() = default;
  WorkQueue(const WorkQueue&) = delete;
  WorkQueue& operator=(const WorkQueue&) = delete;
  ~WorkQueue() { stop(); }

  // Starts the worker; `work` runs every job, one at a time, and should not throw (anything it
  // throws is swallowed so the worker lives on). Call once.
  void start(Options options, std::function<void(Job&)> work) {
    options_ = options;
    if (options_.capacity == 0) options_.capacity = 1;
    work_ = std::move(work);
    worker_ = std::thread([this] { run(); });
  }

  // The worker counts as busy while it runs a job or a job waits for it.
  Pushed push(Job job) {
    Pushed p;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.received;
      const bool busy = running_ || !jobs_.empty();
      p.outcome = busy ? Outcome::Queued : Outcome::Started;
      if (busy && options_.policy == BusyPolicy::Drop) {
        ++stats_.dropped;
        p.outcome = Outcome::DroppedNew;
        p.dropped = std::move(job);
        p.waiting = jobs_.size();
        return p;
      }
      if (jobs_.size() >= options_.capacity) {
        ++stats_.dropped;
        p.outcome = Outcome::DroppedOldest;
        p.dropped = std::move(jobs_.front());
        jobs_.pop_front();
      }
      jobs_.push_back(std::move(job));
      p.waiting = jobs_.size();
    }
    wake_.notify_one();
    return p;
  }

  Stats stats() const {
    std::lock_guard<std::mutex> lock(mutex_);
    Stats s = stats_;
    s.waiting = jobs_.size();
    s.busy = running_;
    return s;
  }

  // Forgets the waiting jobs, waits for the running one to end and joins the worker.
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
      jobs_.clear();
    }
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

 private:
  void run() {
    if (options_.on_start) {
      try {
        options_.on_start();
      } catch (...) {  // as a job's: reported by the caller's function
      }
    }
    for (;;) {
      Job job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
        if (stopping_) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
        running_ = true;
      }
      try {
        work_(job);
      } catch (...) {  // the worker must outlive a bad job; `work` reports its own errors
      }
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.finished;
      running_ = false;
    }
  }

  Options options_;
  std::function<void(Job&)> work_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> jobs_;
  Stats stats_;
  bool running_ = false, stopping_ = false;
  std::thread worker_;
};

}  // namespace erfinv_stage
