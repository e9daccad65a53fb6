// WorkQueue: one worker, jobs in order; the Queue policy drops the oldest waiting job beyond
// its capacity, the Drop policy drops a job that comes while busy; every job is accounted for.
#include "erfinv_stage/ros/work_queue.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace erfinv_stage {
namespace {

// A worker that blocks on each job until released, and records what it ran.
struct Gate {
  std::mutex m;
  std::condition_variable cv;
  bool open = false;
  int started = 0;
  std::vector<int> ran;
  void work(int& job) {
    std::unique_lock<std::mutex> lock(m);
    ++started;
    cv.notify_all();
    cv.wait(lock, [this] { return open; });
    ran.push_back(job);
  }
  void wait_started(int n) {
    std::unique_lock<std::mutex> lock(m);
    cv.wait_for(lock, std::chrono::seconds(10), [&] { return started >= n; });
  }
  void release() {
    std::lock_guard<std::mutex> lock(m);
    open = true;
    cv.notify_all();
  }
};

// Opens the gate when a test ends early (a failed ASSERT), before the queue joins its worker.
struct OpenAtExit {
  Gate& gate;
  ~OpenAtExit() { gate.release(); }
};

template <class Q>
bool wait_finished(const Q& q, std::size_t n) {
  for (int i = 0; i < 1000; ++i) {
    if (q.stats().finished >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

using Q = WorkQueue<int>;

TEST(WorkQueue, QueuePolicyDropsTheOldestWaitingBeyondCapacity) {
  Gate gate;
  Q q;
  OpenAtExit open{gate};
  q.start({BusyPolicy::Queue, 2}, [&](int& j) { gate.work(j); });
  EXPECT_EQ(q.push(1).outcome, Q::Outcome::Started);
  gate.wait_started(1);
  EXPECT_TRUE(q.stats().busy);
  const Q::Pushed p2 = q.push(2);
  EXPECT_EQ(p2.outcome, Q::Outcome::Queued);
  EXPECT_EQ(p2.waiting, 1u);
  EXPECT_EQ(q.push(3).outcome, Q::Outcome::Queued);
  const Q::Pushed p4 = q.push(4);
  EXPECT_EQ(p4.outcome, Q::Outcome::DroppedOldest);
  ASSERT_TRUE(p4.dropped);
  EXPECT_EQ(*p4.dropped, 2);
  EXPECT_EQ(p4.waiting, 2u);
  gate.release();
  ASSERT_TRUE(wait_finished(q, 3));
  q.stop();
  EXPECT_EQ(gate.ran, (std::vector<int>{1, 3, 4}));
  const Q::Stats s = q.stats();
  EXPECT_EQ(s.received, 4u);
  EXPECT_EQ(s.dropped, 1u);
  EXPECT_EQ(s.finished, 3u);
  EXPECT_EQ(s.received, s.finished + s.dropped);
}

TEST(WorkQueue, DropPolicyDropsWhatComesWhileBusy) {
  Gate gate;
  Q q;
  OpenAtExit open{gate};
  q.start({BusyPolicy::Drop, 5}, [&](int& j) { gate.work(j); });
  EXPECT_EQ(q.push(1).outcome, Q::Outcome::Started);
  gate.wait_started(1);
  for (int j = 2; j <= 4; ++j) {
    const Q::Pushed p = q.push(j);
    EXPECT_EQ(p.outcome, Q::Outcome::DroppedNew);
    ASSERT_TRUE(p.dropped);
    EXPECT_EQ(*p.dropped, j);
  }
  gate.release();
  ASSERT_TRUE(wait_finished(q, 1));
  EXPECT_EQ(q.push(5).outcome, Q::Outcome::Started) << "idle again";
  ASSERT_TRUE(wait_finished(q, 2));
  q.stop();
  EXPECT_EQ(gate.ran, (std::vector<int>{1, 5}));
  EXPECT_EQ(q.stats().dropped, 3u);
}

TEST(WorkQueue, AThrowingJobDoesNotStopTheWorker) {
  Q q;
  std::atomic<int> ok{0};
  q.start({}, [&](int& j) {
    if (j == 1) throw std::runtime_error("bad job");
    ++ok;
  });
  q.push(1);
  ASSERT_TRUE(wait_finished(q, 1));
  q.push(2);
  ASSERT_TRUE(wait_finished(q, 2));
  EXPECT_EQ(ok.load(), 1);
}

TEST(WorkQueue, StopForgetsWaitingJobsAndJoins) {
  Gate gate;
  Q q;
  OpenAtExit open{gate};
  q.start({}, [&](int& j) { gate.work(j); });
  q.push(1);
  gate.wait_started(1);
  q.push(2);
  q.push(3);
  std::thread stopper([&] { q.stop(); });
  for (int i = 0; i < 1000 && q.stats().waiting > 0; ++i)  // stop() has forgotten 2 and 3
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  gate.release();
  stopper.join();
  EXPECT_EQ(gate.ran, (std::vector<int>{1}));
  EXPECT_EQ(q.stats().waiting, 0u);
}

}  // namespace
}  // namespace erfinv_stage
