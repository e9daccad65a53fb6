# Stage driver (erfinv_stage/StageDriverNodelet) on the MOCK backend: a simulated STR4 and
# carriage that runs the real executor code path in real time. Loaded into ~ after
# config/stage.yaml (travel, v_max, a_max, axis_direction, frames), which it does not repeat.
# Every key is checked at start-up; a bad value stops the driver naming key, value and bound.
# Units: mm, s unless the key says _us (microseconds).

# Backend: mock | gpiod.
backend: mock

# ---- drive (STR4 STEP/DIR inputs) ----
# Steps per mm of carriage travel = motor steps/rev x microsteps / lead: 200 x 4 / 5 mm = 160.
steps_per_mm: 160.0
# Highest step rate the drive and backend can hold, steps/s (> 0). With steps_per_mm this caps
# the speed (20000 / 160 = 125 mm/s); a plan above it is rejected before anything moves. On the
# shared VM the wake-up jitter is tens of us, so the mock stays at 20 kHz.
max_step_rate: 20000.0
# Shortest STEP pulse / inactive time the drive registers, us (> 0).
min_pulse_width_us: 2.5
# Width of the STEP pulses sent, us (>= min_pulse_width_us).
step_pulse_width_us: 5.0
# DIR stable before (setup) and after (hold) each STEP active edge, us (>= 0).
dir_setup_us: 5.0
dir_hold_us: 5.0

# ---- executor (hard timing) ----
# Try SCHED_FIFO + mlockall for the step thread (warns and carries on when not permitted).
realtime: true
# SCHED_FIFO priority, 1..99.
realtime_priority: 80
# mlockall(MCL_CURRENT | MCL_FUTURE): no page faults while stepping.
lock_memory: true
# Pin the step thread to this CPU (-1: any). Keep other work off that CPU (taskset the other
# processes, or isolcpus=N on the kernel command line); launch/mock_capture.launch: step_cpu.
cpu_affinity: -1
# Heap touched at start-up and kept, MB (0..4096; 0: none). Process-wide (malloc stops trimming
# and mmap-ing): set it only where the stage driver has a process of its own.
prefault_heap_mb: 0
# Busy-wait the last N us before each deadline (0: sleep only; costs a core while moving).
spin_us: 0.0
# Edges later than this are counted in the timing statistics, us (> 0).
lateness_threshold_us: 100.0
# An edge later than this aborts the move (stop ramp, move invalid), us (>= 0; 0: never).
# Never on the mock: its carriage follows the edges whenever they come, the executed PSF and
# the motion estimator's model take a late stretch in, and the report gives the lateness. On a
# stock kernel (PREEMPT_NONE, a VM) a SCHED_FIFO thread alone sees wake-ups tens of ms late
# under load (erfinv_bench_timing's floor). Set it from the optics on hardware (str4_stage.yaml).
abort_lateness_us: 0.0
# Deceleration of stop ramps (cancel, ~stop, abort), mm/s^2 (>= 0; 0: the stage's a_max).
stop_deceleration: 0.0
# Time from the goal's acceptance to t0 of the move, s (lines set up, DIR settled).
lead_time: 0.05

# ---- positioning moves (~move_to, e.g. back to a capture's x0) ----
# Cruise speed, mm/s (> 0, <= the stage's v_max), when the request leaves speed 0, and the
# acceleration of the trapezoid, mm/s^2 (> 0, <= the stage's a_max). At 100 mm/s (16 k steps/s)
# the mock's step thread fell 20-100 ms behind on the shared VM; 40 mm/s keeps up.
positioning_speed: 40.0
positioning_accel: 1000.0
# A positioning or capture move lasting longer than this is refused, s (0.1 .. 86400).
max_move_duration: 600.0

# ---- camera trigger ----
# Drive the TRIGGER line at the exposure.
trigger_enabled: true
# width: the pulse is the exposure (rise at start, fall at end); edge: rise starts it.
trigger_mode: width
# Pulse width in edge mode, s (> 0).
trigger_pulse_width: 0.001
# pulse_train (one camera in trigger-width mode): short frame pulses before and after the
# exposure pulse, for motion estimation from the approach and the exit. pre/post_frames 0..1000
# (0: none); pre frame k spans [start - k P, start - k P + w], post frame k [end + k P - w,
# end + k P] with P = frame_period >= camera_min_frame_period (the camera's shortest frame
# period, s) and 0 < w = frame_width < P; every pulse must lie inside the move.
trigger:
  pre_frames: 0
  post_frames: 0
  frame_period: 0.01
  frame_width: 0.001
  camera_min_frame_period: 0.002

# ---- the executed PSF (~psf, the execute result): the camera geometry of the planner ----
psf:
  px_per_mm: 8.0      # > 0, the planner's px_per_mm
  angle_deg: 180.0    # -360 .. 360, the planner's angle_deg (the mock camera's motion angle)
  # L1(executed PSF, planned PSF) above this flags the capture (0 .. 2).
  max_l1: 0.05

# ---- homing, state output ----
# Where the carriage is at start-up (homed), mm, within the travel. The mock starts there.
home_position: 0.0
# Enable the drive at start-up (else call ~enable).
enable_on_start: true
# The mock carriage starts at home_position, so its position is known (on hardware the
# default false refuses every move until ~assert_position).
position_known_at_start: true

# ---- safety ----
# A move whose client sent ~heartbeat (StageDriverClient does, e.g. the coordinator) is stopped
# when no heartbeat comes for this long, s (0: off; 0 .. 3600). A client that never beats
# (rosservice call) is not watched.
heartbeat_timeout: 2.0
# E-stop input: source none, gpiod (a libgpiod line: chip, offset), or mock (a simulated
# button, std_msgs/Bool on ~mock/estop). Active: stop ramp, latched until ~reset.
estop:
  source: none
  offset: -1
# joint_states and tf stage_base -> carriage rate, Hz (1..1000).
joint_state_rate: 50.0
# Joint name in joint_states.
joint_name: carriage
# Sample interval of ~executed (dense executed trajectory), s (1e-5 .. 0.1).
executed_sample_dt: 0.001
# Mock only: sample interval of the simulated carriage (~ground_truth, ~exposed_ground_truth,
# ~ground_truth_slice), s (1e-5 .. 0.1; default executed_sample_dt). A stream frame waits for the
# first sample at or past its exposure end: 0.25 ms keeps that wait short.
truth_sample_dt: 0.00025
# Once the move has played this long past the camera's exposure end (s, 0 .. 1; + the mock's
# trigger latency), the exposure event (~exposure), the executed PSF (~psf) and, on the mock, the
# simulated carriage so far (~exposed_ground_truth) are published mid-move, so that the camera and
# the coordinator start at once, not after the move (pulse_train: only after the move, its frame
# pulses follow the exposure; backend hal: after the move, its servo stream has no edges to read).
early_exposure_margin: 0.01
# ~exposed_executed (the executed motion up to this long past the exposure end, s, 0 .. 1) goes
# out mid-move for the motion estimator: keep it >= the camera's stream margin (0.05) + 10 ms.
early_motion_margin: 0.06
# Mock only: ~ground_truth_slice, the simulated carriage's positions in pieces during a capture,
# every this many s (0.001 .. 1; at most one per progress report), for the mock camera's live
# stream: a frame waits for the slice that reaches its exposure end.
truth_slice_period: 0.001
# The driver's worker reads the move this often while it plays (mid-move messages), s
# (0.001 .. 0.1; ~3 us a read on the mock); the action's feedback goes out every
# feedback_period, s (0.001 .. 10). Measured with bench/demo_reliability: at 0.5 ms the step
# thread's worst edges were 11-22 ms late in 5 of 6 idle runs, at 1 ms 3.5-7 ms (one 14.6).
progress_period: 0.001
# SCHED_FIFO priority of that loop while a move plays (0 .. 98, below realtime_priority; 0:
# normal scheduling). At normal priority it waited up to ~3 ms for a CPU beside the mock
# camera's renderer, and the slices with it (bench/erfinv_bench_capture).
progress_realtime_priority: 10
feedback_period: 0.05
# Points of ~lateness (per-edge lateness of each capture, for plots), 2 .. 1e6; beyond it runs
# of consecutive edges are shown by their latest edge.
lateness_max_points: 2000
# A goal's samples must agree with the plan rebuilt from its spec within this, mm.
sample_tolerance: 1.0e-6
# Static tf carriage -> camera: translation (m) and roll/pitch/yaw (rad).
camera_x: 0.0
camera_y: 0.0
camera_z: 0.05
camera_roll: 0.0
camera_pitch: 0.0
camera_yaw: 0.0

# ---- mock faults (all off by default) ----
mock:
  # Steps asking for more than this acceleration are missed (torque limit), mm/s^2 (0: off).
  torque_accel_limit: 0.0
  # The carriage follows its steps this much later, s.
  lag: 0.0
  # Relative steps_per_mm error of the real stage (-0.5 .. 0.5).
  scale_error: 0.0
  # The camera exposure starts/ends this long after the trigger edges, s.
  trigger_latency: 0.0
  # The carriage stalls after N taken steps (-1: off).
  stall_after_steps: -1
  # The drive disconnects after N edges (-1: off).
  disconnect_after_edges: -1
  # A load hiccup: the step thread is held hiccup_us (0..1e6; 0: off) at edge hiccup_after_edges
  # (>= 1) of the first hiccup_moves moves that reach it; beyond abort_lateness_us it aborts the move.
  hiccup_us: 0.0
  hiccup_after_edges: 200
  hiccup_moves: 1
  # missed_steps steps in a row are lost after missed_steps_after steps (a slip; 0: off).
  missed_steps: 0
  missed_steps_after: 0
# The driver reads mock/* again at every capture goal: rosparam set between captures.
