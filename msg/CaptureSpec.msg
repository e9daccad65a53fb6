# What to capture: the geometry of the move and the exposure profile (docs/MATH.md §1).
# Units: mm, s, mm/s.
# profile: linear | parabolic | erfinv | dwell | uniform | gaussian | parabolic_rtd | table |
#   optimal (rtd_table_*: its designed samples; empty: the planner designs it) |
#   recommend (planner requests only: replaced by the profile it chooses)
string profile
float64 x0            # start of the move, mm
float64 xf            # end of the move, mm
float64 x_eps         # exposure position (window centre), mm
float64 t0            # start time, s
float64 tau           # exposure duration, s
float64 gamma         # window half-length, mm
float64 entry_speed   # v_e, mm/s (0: derived from delta where the profile allows it)
float64 delta         # erfinv/gaussian sigma, mm (0: solved from entry_speed)
bool paper_timing     # the paper's instant start at v_e instead of an executable move
float64[] rtd_table_y      # profiles "table", "optimal": y = x - x_eps samples, mm
float64[] rtd_table_value  # profiles "table", "optimal": RTD shape at those samples (any scale)
