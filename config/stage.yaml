# The linear stage: travel, limits, axis direction and frame ids.
# Loaded into the private namespace of every nodelet that needs it (planner, stage_driver, ...);
# read by erfinv_stage::load_stage_config (include/erfinv_stage/ros/params.hpp), which checks
# every value at start-up and stops the nodelet with an error naming the key, value and bound.
# Units: mm, s. Positions are stage x, along +x of frame_stage_base (published in metres).

# Travel of the carriage, mm. Every plan must stay within [travel_min, travel_max].
# travel_min < travel_max; both 0 means no travel limit (.inf / -.inf are also accepted).
travel_min: 0.0
travel_max: 120.0

# Speed limit, mm/s (>= 0; 0: no limit). The window's peak speed and the approach/exit must fit.
v_max: 250.0

# Acceleration limit, mm/s^2 (>= 0; 0: no limit). The erfinv window's entry acceleration is
# -gamma v_e^2 / delta^2 (-3211 mm/s^2 at gamma 3, v_e 50: docs/MATH.md §4.5); plans above the
# limit are refused with the largest feasible entry speed.
a_max: 20000.0

# Jerk limit of the approach and exit segments, mm/s^3 (>= 0; 0: no limit).
j_max: 0.0

# Lowest speed allowed during the exposure, mm/s (>= 0, <= v_max; 0: no limit): for a platform
# that must keep moving (a mobile robot cannot stop). Plans whose window is slower are refused
# (dwell and parabolic stop at x_eps); profile: optimal and recommend keep to it.
v_min: 0.0

# +1: positive stage x is the drive's positive direction; -1: the axis is mounted reversed and
# the stage driver inverts DIR. Messages, tf and plans always use stage x along +x.
axis_direction: 1

# tf frame ids: the fixed stage frame, the moving carriage (stage_base -> carriage, dynamic)
# and the camera on it (carriage -> camera, static).
frame_stage_base: stage_base
frame_carriage: carriage
frame_camera: camera
