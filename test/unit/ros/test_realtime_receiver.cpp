// RealtimeReceiver: its queue's callbacks run on its own thread, in order, until it is
// destroyed; at priority 0 it says it runs at normal scheduling, and without SCHED_FIFO rights
// it says why. (roscpp's poll thread, raised with raise_poll_thread, needs a running node: the
// mock_camera rostest reads both from the diagnostics.)
#include "erfinv_stage/ros/realtime_receiver.hpp"

#include <gtest/gtest.h>
#include <ros/callback_queue_interface.h>

#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace erfinv_stage {
namespace {

struct Recorder {
  std::mutex m;
  std::condition_variable cv;
  std::vector<int> order;
  std::vector<std::thread::id> threads;
  std::vector<int> policies;
};

class Record : public ros::CallbackInterface {
 public:
  Record(Recorder* r, int n) : r_(r), n_(n) {}
  CallResult call() override {
    std::lock_guard<std::mutex> lock(r_->m);
    r_->order.push_back(n_);
    r_->threads.push_back(std::this_thread::get_id());
    r_->policies.push_back(sched_getscheduler(0));
    r_->cv.notify_all();
    return Success;
  }

 private:
  Recorder* r_;
  int n_;
};

bool wait_for(Recorder& r, std::size_t n) {
  std::unique_lock<std::mutex> lock(r.m);
  return r.cv.wait_for(lock, std::chrono::seconds(10), [&] { return r.order.size() >= n; });
}

TEST(RealtimeReceiver, ItsQueueRunsOnItsOwnThreadInOrder) {
  Recorder r;
  {
    RealtimeReceiver receiver(0, false);
    for (int i = 0; i < 5; ++i) receiver.queue()->addCallback(boost::make_shared<Record>(&r, i));
    ASSERT_TRUE(wait_for(r, 5));
    EXPECT_EQ(receiver.status(), "receiver: normal scheduling (priority 0); network thread: normal scheduling (not raised)");
  }
  EXPECT_EQ(r.order, (std::vector<int>{0, 1, 2, 3, 4}));
  for (const auto& id : r.threads) {
    EXPECT_NE(id, std::this_thread::get_id());
    EXPECT_EQ(id, r.threads.front());
  }
}

// Whether this process may use SCHED_FIFO (then the receiver must).
bool fifo_permitted() {
  bool permitted = false;
  std::thread([&] {
    sched_param p{};
    p.sched_priority = 7;
    permitted = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
  }).join();
  return permitted;
}

TEST(RealtimeReceiver, ItsThreadRunsAtTheGivenPriorityOrSaysWhyNot) {
  Recorder r;
  RealtimeReceiver receiver(7, false);
  receiver.queue()->addCallback(boost::make_shared<Record>(&r, 0));
  ASSERT_TRUE(wait_for(r, 1));
  const std::string s = receiver.status();
  EXPECT_EQ(r.policies.front() == SCHED_FIFO, fifo_permitted()) << s;
  if (r.policies.front() == SCHED_FIFO) {
    EXPECT_EQ(s.rfind("receiver: SCHED_FIFO priority 7;", 0), 0u) << s;
  } else {  // not permitted here: a reason, not a claim
    EXPECT_EQ(s.find("SCHED_FIFO priority 7"), std::string::npos) << s;
    EXPECT_NE(s.find("receiver: "), std::string::npos) << s;
  }
}

}  // namespace
}  // namespace erfinv_stage
