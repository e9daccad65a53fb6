# Stage driver (erfinv_stage/StageDriverNodelet) on the REAL drive: an Applied Motion STR4 on
# Linux GPIO lines through libgpiod (v1 API). Loaded into ~ after config/stage.yaml (travel,
# v_max, a_max, axis_direction, frames). Check every value against the wiring and the drive's
# DIP switches before enabling. Every key is checked at start-up; a bad value stops the driver.
# Units: mm, s unless the key says _us (microseconds).

# Backend: mock | gpiod.
backend: gpiod

# ---- drive (STR4 STEP/DIR inputs) ----
# Steps per mm = motor steps/rev x microsteps (STR4 DIP switches) / lead: 200 x 16 / 5 mm = 640.
steps_per_mm: 640.0
# Highest step rate, steps/s. Derive it from the measured timing floor of this PC
# (erfinv_bench_timing): with p99 wake-up lateness L, keep the step interval well above L.
# 20 kHz (100 mm/s at 640 steps/mm) suits a PREEMPT_RT PC; lower it on a stock kernel.
max_step_rate: 20000.0
# STR4 inputs need >= 0.25 us pulses (2 MHz); userspace GPIO edges are far slower anyway. us.
min_pulse_width_us: 2.5
step_pulse_width_us: 5.0
# DIR setup/hold around STEP active edges, us.
dir_setup_us: 5.0
dir_hold_us: 5.0

# ---- executor (hard timing) ----
realtime: true            # SCHED_FIFO + mlockall (warn and carry on when not permitted)
realtime_priority: 80     # SCHED_FIFO priority, 1..99
lock_memory: true         # mlockall(MCL_CURRENT | MCL_FUTURE)
cpu_affinity: -1          # pin the step thread to this CPU (-1: any); isolcpus= that CPU
prefault_heap_mb: 32      # heap touched at start-up and kept, MB (0..4096; own process only)
spin_us: 20.0             # busy-wait the last N us before each deadline (less jitter, one core)
lateness_threshold_us: 50.0  # edges later than this are counted, us
abort_lateness_us: 2000.0    # an edge later than this aborts the move (stop ramp), us; 0: never
stop_deceleration: 0.0       # stop ramps, mm/s^2; 0: the stage's a_max
lead_time: 0.05              # acceptance -> t0 of the move, s
positioning_speed: 50.0      # ~move_to cruise speed when the request says 0, mm/s (<= v_max)
positioning_accel: 500.0     # ~move_to acceleration, mm/s^2 (<= a_max)
max_move_duration: 600.0     # a longer move is refused, s (0.1 .. 86400)

# ---- camera trigger ----
trigger_enabled: true
trigger_mode: width          # width: pulse = exposure; edge: rising edge starts it
trigger_pulse_width: 0.001   # edge mode pulse, s
trigger:                     # pulse_train: short frames around the exposure (width mode only)
  pre_frames: 0              # frame pulses before the exposure pulse (0: none)
  post_frames: 0             # and after it
  frame_period: 0.01         # s between frame pulses, >= camera_min_frame_period
  frame_width: 0.001         # s, each frame's exposure, < frame_period
  camera_min_frame_period: 0.002  # s, the camera's shortest frame period (its datasheet)
psf:                         # the executed PSF: the planner's camera geometry
  px_per_mm: 8.0
  angle_deg: 0.0
  max_l1: 0.05               # flag a capture whose executed PSF strays this far from the plan's

# ---- homing, state output ----
# Open loop: at start-up the carriage must be at home_position (homed by hand or a homing run).
home_position: 0.0
enable_on_start: false       # enable explicitly with ~enable once the stage is clear
# Open loop: after a (re)start the position is unknown and every move is refused until the
# carriage is homed and ~assert_position is called (true: trust home_position at start-up).
position_known_at_start: false

# ---- safety ----
heartbeat_timeout: 1.0       # s: a move whose client stops its ~heartbeat is stopped (0: off)
estop:                       # e-stop input: stop ramp, every move refused until ~reset
  # source: gpiod            # default: gpiod when offset >= 0, else none; hal: the pin erfinv_stage.estop (hal_stage.yaml)
  chip: gpiochip0
  offset: -1                 # -1: none wired; else the line offset
  active_low: true           # pressed = low (normally closed to ground)
  poll_period: 0.001         # s (1e-4 .. 0.1)
joint_state_rate: 50.0       # Hz
joint_name: carriage
executed_sample_dt: 0.001    # s
early_exposure_margin: 0.01  # ~exposure and ~psf mid-move this long past the exposure end, s (gpiod; hal: at the end)
early_motion_margin: 0.06    # ~exposed_executed to this long past the exposure end, s (>= stream margin + 10 ms)
progress_period: 0.005       # the worker reads the playing move this often, s (0.001 .. 0.1)
progress_realtime_priority: 0  # its SCHED_FIFO priority while a move plays (0: normal; below realtime_priority)
feedback_period: 0.05        # action feedback period, s
lateness_max_points: 2000    # points of ~lateness per capture (2 .. 1e6; beyond: each run's latest edge)
sample_tolerance: 1.0e-6     # mm
camera_x: 0.0                # static tf carriage -> camera, m and rad
camera_y: 0.0
camera_z: 0.05
camera_roll: 0.0
camera_pitch: 0.0
camera_yaw: 0.0

# ---- GPIO lines (libgpiod v1) ----
gpiod:
  # Chip name (gpiochip0) or path (/dev/gpiochip0).
  chip: gpiochip0
  # Consumer label shown by gpioinfo.
  consumer: erfinv_stage
  # Line offsets on the chip (-1: not wired; STEP and DIR must be wired) and whether each line
  # is active-low (e.g. through an open-drain stage with pull-up into the STR4's opto inputs).
  step_offset: 17
  step_active_low: false
  dir_offset: 27
  dir_active_low: false
  enable_offset: 22
  enable_active_low: false
  trigger_offset: 23
  trigger_active_low: false
