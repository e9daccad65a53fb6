// PiMutex: the classic priority inversion, on one CPU under SCHED_FIFO. A low-priority thread
// holds the mutex, a medium one spins, a high one waits for the mutex. With inheritance the low
// thread runs at the high one's priority and lets go before the medium one is done; without it
// the medium one starves the holder and the high one waits for all of its spin. Work is counted
// in thread CPU time, so the order does not depend on how fast or how loaded the machine is.
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "erfinv_stage/timing/pi_mutex.hpp"

namespace erfinv_stage {
namespace {

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

void spin_cpu(double seconds) {
  const double until = thread_cpu_seconds() + seconds;
  while (thread_cpu_seconds() < until) {
  }
}

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

bool fifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}

TEST(PiMutex, IsLockableAndTryLockSeesItHeld) {
  PiMutex m;
  {
    std::unique_lock<PiMutex> l(m);
    std::thread t([&] { EXPECT_FALSE(m.try_lock()); });
    t.join();
  }
  EXPECT_TRUE(m.try_lock());
  m.unlock();
}

TEST(PiMutex, TheHolderInheritsTheWaitersPriority) {
  if (sysconf(_SC_NPROCESSORS_ONLN) < 2) GTEST_SKIP() << "needs 2 CPUs (the test's own thread runs on the second)";
  {
    std::atomic<bool> ok{false};
    std::thread probe([&] { ok = fifo(10); });
    probe.join();
    if (!ok) GTEST_SKIP() << "SCHED_FIFO not permitted here (needs CAP_SYS_NICE or an rtprio limit)";
  }
  cpu_set_t saved;
  pthread_getaffinity_np(pthread_self(), sizeof saved, &saved);
  ASSERT_TRUE(pin(1));  // this (normal-priority) thread must not compete for CPU 0

  PiMutex m;
  std::atomic<bool> held{false}, medium_running{false}, medium_done{false};
  std::atomic<int> high_saw_medium_done{-1};
  std::thread low([&] {
    pin(0);
    fifo(10);
    std::lock_guard<PiMutex> l(m);
    held = true;
    while (!medium_running) {
    }
    spin_cpu(0.02);  // the critical section: 20 ms of CPU
  });
  while (!held) std::this_thread::yield();
  std::thread medium([&] {
    fifo(20);
    pin(0);
    medium_running = true;
    spin_cpu(0.3);
    medium_done = true;
  });
  while (!medium_running) std::this_thread::yield();
  std::thread high([&] {
    fifo(30);
    pin(0);
    std::lock_guard<PiMutex> l(m);
    high_saw_medium_done = medium_done ? 1 : 0;
  });
  high.join();
  medium.join();
  low.join();
  pthread_setaffinity_np(pthread_self(), sizeof saved, &saved);
  EXPECT_EQ(high_saw_medium_done.load(), 0)
      << "the high-priority waiter got the mutex only after the medium thread's whole spin: "
         "the holder did not inherit its priority";
}

}  // namespace
}  // namespace erfinv_stage
