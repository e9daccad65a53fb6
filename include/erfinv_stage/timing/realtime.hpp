// Real-time settings of the calling thread: SCHED_FIFO priority and mlockall. Where the OS does
// not permit them the caller gets the reason and carries on (timing is then only measured).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace erfinv_stage {

struct RealtimeConfig {
  bool enabled = true;  // try SCHED_FIFO + mlockall at all
  int priority = 80;    // SCHED_FIFO priority (1..99)
  bool lock_memory = true;
  int cpu = -1;         // pin the thread to this CPU (-1: any); keep other work off it (isolcpus)
  // Stack the thread touches at start (locked by mlockall's MCL_FUTURE, faulted in now, not at
  // the first deep call inside a move), bytes.
  std::size_t prefault_stack = 256 * 1024;
  // Heap touched and kept at start-up, bytes (0: none): with it, malloc no longer trims nor
  // uses mmap, so the thread's allocations come from pages already locked (process-wide: for a
  // process of its own, as launch/mock_capture.launch gives the stage driver).
  std::size_t prefault_heap = 0;
};

// Scheduling events of one thread (getrusage RUSAGE_THREAD), for the lateness diagnosis: page
// faults and involuntary context switches (preemption) while a move plays.
struct ThreadUsage {
  long minor_faults = 0, major_faults = 0;
  long voluntary_switches = 0, involuntary_switches = 0;
  int cpu = -1;  // the CPU it ran on last
  static ThreadUsage now();
  ThreadUsage since(const ThreadUsage& start) const;
};

struct RealtimeStatus {
  bool fifo = false, locked = false, pinned = false;
  std::vector<std::string> warnings;
  bool realtime() const { return fifo && locked; }
};

// Applies to the calling thread (priority) and the process (mlockall, MCL_CURRENT|MCL_FUTURE).
RealtimeStatus make_thread_realtime(const RealtimeConfig& config);

// mlockall once per process (later calls return the first outcome at no cost). Locking a large
// process takes ~100 ms, so the executor does it when constructed, not when a move starts.
// Returns false with the reason in *warning when not permitted.
bool lock_process_memory(std::string* warning);

// Raises the calling thread to SCHED_FIFO (the config's priority) while it lives and restores
// its policy after; nothing when the config disables real time or it is not permitted. A thread
// created meanwhile inherits SCHED_FIFO, so it runs at once instead of waiting behind every
// normal thread of a loaded PC (measured: the first edge 20-95 ms late, beyond a 50 ms
// lead_time, with two CPU hogs beside the demo).
class ScopedFifo {
 public:
  explicit ScopedFifo(const RealtimeConfig& config);
  ~ScopedFifo();
  ScopedFifo(const ScopedFifo&) = delete;
  ScopedFifo& operator=(const ScopedFifo&) = delete;
  bool raised() const { return raised_; }

 private:
  bool raised_ = false;
  int policy_ = 0;
  int priority_ = 0;
};

// Once per process: stops malloc from trimming or mmap-ing (M_TRIM_THRESHOLD, M_MMAP_MAX), then
// allocates, touches and frees `bytes`, so later allocations reuse resident (locked) pages.
void prefault_heap(std::size_t bytes);

}  // namespace erfinv_stage
