# Lateness of executed edges against their absolute deadlines (CLOCK_MONOTONIC).
uint32 edges
float64 p50_us
float64 p99_us
float64 max_us
float64 threshold_us
uint32 over_threshold
bool realtime             # SCHED_FIFO and mlockall were in effect
bool aborted_late         # an edge was later than abort_lateness_us: the move ended on a stop ramp, void
float64 abort_lateness_us # the driver's abort bound, us (0: it never aborts for lateness)
