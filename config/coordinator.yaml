# The capture coordinator (erfinv_stage/CaptureCoordinatorNodelet, private namespace ~).
# One action goal (~capture) = plan -> execute -> image -> refine PSF -> deblur -> report.
# Every key is checked at start-up; a bad value stops the nodelet naming key, value and bound.

# Timeouts, s (> 0). Each phase that waits fails the capture with a clear reason and stops the
# stage when it runs out.
plan_timeout: 5.0          # planner/plan and stage_driver/execute must be up within this
move_timeout_margin: 10.0  # the move must end within t_f + this
image_timeout: 10.0        # the exposure must arrive within this after the exposure event (mid-move, or the move's end)
psf_timeout: 10.0          # the refined PSF (motion_estimator/psf) within this after the image

# A move the stage driver aborts for lateness (an edge later than its abort_lateness_us: load on
# the PC) is moved back to x0 and tried again this many times (0..3; 0: fail at once). The
# report counts the attempts (attempts, retries) and the message says RETRIED.
lateness_retries: 1

# An image belongs to the capture when its stamp is the exposure start within this, s.
stamp_tolerance: 0.005

# Richardson-Lucy defaults when the goal leaves them 0 / empty / false (the same keys, defaults
# and bounds as config/deblur.yaml: deconvolution/restore.hpp).
iterations: 30             # 1 .. 2000
boundary: symmetric        # zero | symmetric | periodic | taper (docs/MATH.md §13)
damping: 0.0               # deconvlucy's DAMPAR in image units, 0 .. 1 (0: off)
accelerate: false          # Biggs-Andrews vector acceleration
init: constant             # constant (0.5, as scikit-image) | observed
threads: 0                 # 0 .. 256; 0: OpenCV's default

# Positioning: the stage driver runs a plan only from where the carriage is, so a capture whose
# x0 is not where joint_states puts the carriage first moves there with stage_driver/move_to.
positioning_speed: 0.0     # mm/s (>= 0; 0: the stage driver's positioning speed)
positioning_timeout: 30.0  # s (> 0): the positioning move must end within this
position_tolerance: 0.001  # mm (> 0): closer than this to x0 counts as there
joint_name: carriage       # the carriage's joint in joint_states

# Where a goal's save_dir may write: a relative save_dir goes below this folder, an absolute one
# must lie within it; "..", or a path or symlink leading out of it, rejects the goal. Default
# (this key absent): $ROS_HOME/erfinv_captures (~/.ros/erfinv_captures).
# save_root: /path/to/captures
