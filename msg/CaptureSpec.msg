# What to capture: the geometry of the move and the exposure profile (docs/MATH.md §1).
# Units: mm, s, mm/s.
# Defaults: the planner's ~plan service fills a field left at 0 / empty from its configuration
# (config/planner.yaml) and says which in its response's message ("defaults: tau 0.5, ..."):
#   profile ""                   -> ~profile
#   tau 0, gamma 0               -> ~tau, ~gamma (an exposure of 0 s or a window of 0 mm is no capture)
#   x0, xf, x_eps all 0          -> ~x0, ~xf, ~x_eps and ~t0, as a group
#   entry_speed 0 and delta 0    -> ~entry_speed and ~delta
# Anywhere else (erfinv_plan, the core) every field is used as given.
# profile: linear | parabolic | erfinv | dwell | uniform | gaussian | parabolic_rtd | table |
#   optimal (rtd_table_*: its designed samples; empty: the planner designs it) |
#   recommend (planner requests only: replaced by the profile it chooses)
string profile
float64 x0            # start of the move, mm
float64 xf            # end of the move, mm
float64 x_eps         # exposure position (window centre), mm
float64 t0            # start time, s, 0 .. 1e6
float64 tau           # exposure duration, s
float64 gamma         # window half-length, mm
float64 entry_speed   # v_e, mm/s (0: derived from delta where the profile allows it)
float64 delta         # erfinv/gaussian sigma, mm (0: solved from entry_speed)
bool paper_timing     # the paper's instant start at v_e instead of an executable move
float64[] rtd_table_y      # profiles "table", "optimal": y = x - x_eps samples, mm
float64[] rtd_table_value  # profiles "table", "optimal": RTD shape at those samples (any scale)
