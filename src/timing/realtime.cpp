#include "erfinv_stage/timing/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <mutex>

namespace erfinv_stage {

bool lock_process_memory(std::string* warning) {
  static std::once_flag once;
  static bool locked = false;
  static std::string why;
  std::call_once(once, [] {
    locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    if (!locked) why = std::string("mlockall failed (") + std::strerror(errno) + "); page faults may add latency";
  });
  if (!locked && warning) *warning = why;
  return locked;
}

RealtimeStatus make_thread_realtime(const RealtimeConfig& c) {
  RealtimeStatus s;
  if (!c.enabled) {
    s.warnings.push_back("real-time scheduling disabled by configuration");
    return s;
  }
  sched_param p{};
  p.sched_priority = std::clamp(c.priority, sched_get_priority_min(SCHED_FIFO),
                                sched_get_priority_max(SCHED_FIFO));
  const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (err == 0) s.fifo = true;
  else s.warnings.push_back(std::string("SCHED_FIFO priority ") + std::to_string(p.sched_priority) +
                            " not permitted (" + std::strerror(err) + "); running at normal priority");
  if (c.lock_memory) {
    std::string why;
    s.locked = lock_process_memory(&why);
    if (!s.locked) s.warnings.push_back(why);
  } else {
    s.warnings.push_back("memory locking disabled by configuration");
  }
  return s;
}

}  // namespace erfinv_stage
