#include "erfinv_stage/timing/realtime.hpp"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace erfinv_stage {

ThreadUsage ThreadUsage::now() {
  ThreadUsage u;
  rusage r{};
  if (getrusage(RUSAGE_THREAD, &r) == 0) {
    u.minor_faults = r.ru_minflt;
    u.major_faults = r.ru_majflt;
    u.voluntary_switches = r.ru_nvcsw;
    u.involuntary_switches = r.ru_nivcsw;
  }
  u.cpu = sched_getcpu();
  return u;
}

ThreadUsage ThreadUsage::since(const ThreadUsage& s) const {
  ThreadUsage d = *this;
  d.minor_faults -= s.minor_faults;
  d.major_faults -= s.major_faults;
  d.voluntary_switches -= s.voluntary_switches;
  d.involuntary_switches -= s.involuntary_switches;
  return d;
}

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

ScopedFifo::ScopedFifo(const RealtimeConfig& c) {
  if (!c.enabled) return;
  sched_param old{};
  if (pthread_getschedparam(pthread_self(), &policy_, &old) != 0) return;
  priority_ = old.sched_priority;
  sched_param p{};
  p.sched_priority = std::clamp(c.priority, sched_get_priority_min(SCHED_FIFO),
                                sched_get_priority_max(SCHED_FIFO));
  raised_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}

ScopedFifo::~ScopedFifo() {
  if (!raised_) return;
  sched_param p{};
  p.sched_priority = priority_;
  pthread_setschedparam(pthread_self(), policy_, &p);
}

void prefault_heap(std::size_t bytes) {
  static std::once_flag once;
  if (bytes == 0) return;
  std::call_once(once, [bytes] {
    mallopt(M_TRIM_THRESHOLD, -1);  // freed memory stays with the process
    mallopt(M_MMAP_MAX, 0);         // large blocks come from the (locked) heap too
    auto* p = static_cast<volatile unsigned char*>(std::malloc(bytes));
    if (!p) return;
    for (std::size_t i = 0; i < bytes; i += 4096) p[i] = 0;
    std::free(const_cast<unsigned char*>(p));
  });
}

namespace {

// Touches `bytes` of this thread's stack below the caller's frame, so that the pages are
// present (and, under mlockall, locked) before the thread has deadlines to keep.
__attribute__((noinline)) void prefault_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 16 * 1024;
  volatile unsigned char chunk[kChunk];
  if (bytes > kChunk) prefault_stack(bytes - kChunk);  // first, so it is no tail call
  for (std::size_t i = 0; i < kChunk; i += 4096) chunk[i] = 0;
}

}  // namespace

RealtimeStatus make_thread_realtime(const RealtimeConfig& c) {
  RealtimeStatus s;
  if (!c.enabled) {
    s.warnings.push_back("real-time scheduling disabled by configuration");
    return s;
  }
  if (c.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(c.cpu, &set);
    const int err = c.cpu < CPU_SETSIZE ? pthread_setaffinity_np(pthread_self(), sizeof set, &set) : EINVAL;
    if (err == 0) s.pinned = true;
    else s.warnings.push_back("cannot pin the thread to CPU " + std::to_string(c.cpu) + " (" +
                              std::strerror(err) + "); it runs on any CPU");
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
  prefault_stack(c.prefault_stack);
  return s;
}

}  // namespace erfinv_stage
