# Per-edge lateness of one executed capture (stage driver ~lateness, after each capture goal),
# for plots such as the rviz Capture Monitor panel. The points are decimated to at most the
# driver's ~lateness_max_points: consecutive edges are grouped into runs of edges_per_point and
# each run is shown by its latest edge, so every spike survives. The statistics are over every
# edge (the same as the goal's result).
Header header              # stamp: ROS time of plan time 0 (as the executed trajectory's)
string trajectory_id
float64[] t                # s, plan time of each shown edge's deadline, in play order
float32[] lateness_us      # us, actual - scheduled (early edges: 0); the size of t
uint32 edges_per_point
TimingStats timing         # over every edge: edges, p50, p99, max, threshold, realtime
float64 abort_lateness_us  # an edge later than this aborts the move; 0: never
