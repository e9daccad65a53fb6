# A whole stage move, sampled, plus the spec it was planned from so that a driver can rebuild
# the exact (analytic) trajectory for its step schedule.
uint8 KIND_PLANNED=0
uint8 KIND_EXECUTED=1
uint8 KIND_MEASURED=2

Header header          # stamp: the time t = 0 of the samples (for a plan, when known)
string trajectory_id
uint8 kind
CaptureSpec spec
StageLimitsMsg limits

float64[] t            # s, relative to header.stamp
float64[] x            # mm
float64[] v            # mm/s
float64[] a            # mm/s^2

float64 exposure_start    # s
float64 exposure_end      # s
float64 exposure_start_x  # mm
float64 exposure_end_x    # mm
float64 t_center          # s
float64 t_final           # s
float64 delta             # mm (erfinv/gaussian; 0 otherwise)
float64 amplitude         # A, s/mm (erfinv/gaussian; 0 otherwise)
float64 control_effort    # E over the exposure window, mm s^-1.5
float64 control_effort_move
float64 peak_speed        # mm/s, whole move
float64 peak_accel        # mm/s^2, whole move
