// A mutex with priority inheritance, for state the SCHED_FIFO step thread shares with
// normal-priority readers (status, ground truth). With std::mutex a reader preempted inside its
// few microseconds of critical section holds the step thread until the scheduler runs it again
// (priority inversion: measured on the mock, waits of up to 0.8 ms); here the reader runs at the
// step thread's priority until it unlocks. Meets Lockable, so std::lock_guard and
// std::unique_lock work.
#pragma once

#include <pthread.h>

namespace erfinv_stage {

class PiMutex {
 public:
  PiMutex();  // throws std::system_error if the protocol cannot be set
  ~PiMutex();
  PiMutex(const PiMutex&) = delete;
  PiMutex& operator=(const PiMutex&) = delete;

  void lock();
  bool try_lock();
  void unlock();

 private:
  pthread_mutex_t m_;
};

}  // namespace erfinv_stage
