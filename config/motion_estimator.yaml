# The motion estimator (erfinv_stage/MotionEstimatorNodelet, private namespace ~): tracks the
# short-exposure frame stream with ViSP, fits the stage's motion to the commanded trajectory and
# publishes the refined PSF. Every key is checked at start-up; a bad value stops the nodelet
# naming the key, its value and the bound. Units: mm, s, px.

# ---- camera geometry: must match the camera (mock_camera.yaml) and the planner's PSF ----
# Where the frames come from (second_camera | pulse_train | none, as the mock camera's key):
# second_camera turns the tracked pixels into mm at the tracking camera's own magnification and
# angle (tracking_camera/*: config/tracking_camera.yaml, loaded into ~tracking_camera); pulse_train
# at the capture camera's (px_per_mm, motion_angle_deg below). The PSFs are always drawn at the
# capture camera's.
stream_mode: second_camera
# The capture camera's magnification, px per mm of carriage travel (> 0).
px_per_mm: 8.0
# Direction in the image (degrees, [-360, 360]; 0 = +columns, 90 = +rows) in which the scene
# content moves when the carriage moves +x (the PSF's angle_deg). The camera rides the carriage,
# so the content moves opposite to it: 180 when the camera's columns run along stage +x.
motion_angle_deg: 180.0

# ---- tracking ----
# template: ViSP vpTemplateTracker, translation warp, inverse compositional (the main method);
# klt: ViSP vpKltOpencv features + a robust (median / consensus) translation.
method: template
template_cost: ssd          # ssd or zncc (zncc tolerates exposure changes, ~2x slower)
template_width: 320         # px, centred; clipped to 60% of the frame
template_height: 240
pyramid_levels: 3           # 1 = none; each level halves the image (large motion)
template_sampling: 2        # use every n-th template pixel along each axis (2: 2.5x faster)
max_iterations: 30
min_zncc: 0.8               # a frame matching the template worse than this is lost
min_texture: 2.0            # RMS gradient (grey levels/px, 0..255) below which a view is textureless
klt_max_features: 300
klt_window: 15
klt_pyramid_levels: 4
klt_min_features: 12
klt_inlier_px: 0.5
frame_queue_size: 2000      # the mock camera sends its stream in one burst after the move

# ---- motion fit (latency, scale, position jumps) ----
max_latency: 0.1            # s: the time offset is searched in +-max_latency
fit_scale: true             # fit the steps_per_mm scale error
# What the frames can determine (docs/MATH.md): a parameter whose standard error (from the
# Jacobian and the residuals) is above its bound is held at the executed value (latency 0,
# scale 1) and named unobservable in ~psf and the capture report. Both > 0.
max_latency_stderr: 0.002   # s
max_scale_stderr: 0.002
# The measured PSF replaces the driver's executed one only when an F-test rejects the executed
# motion at this level (1e-12 .. 0.5); otherwise "consistent with executed motion".
significance: 0.001
# frames_share_trigger: true when the frames come from the capture camera itself (trigger-width
# pulse train): they share its trigger latency; false (a second camera): the trigger latency is
# unobservable. Default: true for stream_mode pulse_train, else false (set it to override).
max_jumps: 4                # missed-step / slip events looked for
min_jump: 0.002             # mm: smaller position jumps are noise
# Frames are stamped at their centre time (mock camera); add this to each stamp otherwise.
frame_time_offset: 0.0

# ---- when to trust the estimate (otherwise: the expected PSF, fallback = true, the reason) ----
min_frames: 10              # tracked frames over the move
min_frames_in_window: 4     # tracked frames inside the exposure
max_lost_fraction: 0.25     # of the frames received
max_residual_rms: 0.05      # mm: above it the motion model does not explain the frames
residual_correction: true   # add the smoothed fit residuals to the measured trajectory
residual_smoothing: 3       # frames averaged in that correction
output_dt: 0.0005           # s: sample spacing of ~measured

# ---- timing of the estimate ----
# Early (while the move runs): once the exposure, the executed PSF, the executed motion covering
# the stream window (stage_driver/exposed_executed or ~executed) and the camera's echo (or a
# frame past the window) are in. Otherwise (no early messages) after the move's end, as below.
stream_margin: 0.05         # s (0 .. 10): the stream window ends this long after the exposure
                            # end (the mock camera's stream_margin; a continuous camera: how much
                            # of the stream past the exposure the estimate waits for; a frame
                            # past it ends the wait). pulse_train: no early estimate.
settle_time: 0.3            # s without new frames (after the exposure end) before estimating;
                            # with frame pulses (pulse_train), after every pulse's frame came
max_wait: 5.0               # s without frames after the move ended: estimate with what there is
frame_id: stage_base        # frame of ~measured_path
