# The mock camera (erfinv_stage/MockCameraNodelet, private namespace ~): what the lab's camera on
# the carriage would record. Every key is checked at start-up; a bad value stops the nodelet
# naming the key, its value and the bound. Units: mm, s, px.

# ---- optics and sensor (defaults: the paper's Ximea XiC, 1936 x 1216, 5.86 um pixels) ----
# Magnification px_per_mm = focal_length_px / working_distance_mm (orthographic, flat scene):
# 2400 px (a 14 mm lens) at 300 mm gives 8 px/mm. Both > 0.
focal_length_px: 2400.0
working_distance_mm: 300.0
# Sensor size, px (1 .. 100000), and the region of interest read out (all 0: the full sensor;
# otherwise roi_width, roi_height > 0 and the ROI inside the sensor). Images are ROI-sized;
# camera_info keeps the full-sensor intrinsics with the ROI in its roi field (REP 104).
sensor_width: 1936
sensor_height: 1216
roi_x: 0
roi_y: 0
roi_width: 0
roi_height: 0
# Direction, in the image, in which the scene content moves when the carriage moves +x, degrees
# in [-360, 360]; 0 = +columns, 90 = +rows. This is the PSF's angle_deg: the exposure is
# B = K (x) L with K = psf(executed motion, px_per_mm, motion_angle_deg). 180: the camera's
# columns run along stage +x, so the scene moves toward -columns. Use the same angle for the
# planner's and the motion estimator's PSFs.
motion_angle_deg: 180.0
# ADC bit depth: 8, 12 or 16 (values above full scale saturate; rounding to 2^bits - 1 levels).
bit_depth: 12
# Image encoding: mono8 (needs bit_depth 8), mono16 (levels scaled to 0..65535, i.e.
# value = round(DN * 65535 / (2^bits - 1))) or 32FC1 (the quantized levels on [0, 1]).
encoding: mono16
frame_id: camera

# ---- the scene ----
# An image file read as grey on [0, 1] at the camera's pixel scale, resized by scene_scale
# (0.001 .. 100). Default: Debian's visp-images-data Solvay photograph (2126 x 1463, package
# visp-images-data). With scene_generator texture | checkerboard | bars a generated scene of
# scene_width x scene_height px is used instead (default: the ROI + 400 x 200 px).
scene: /usr/share/visp-images-data/ViSP-images/Solvay/Solvay_conference_1927_Version2_2126x1463.png
scene_scale: 1.0
scene_generator: none
# Where the scene is: true = every capture sees the scene centre at its x_eps (the sensor
# centre looks at the scene centre when the carriage is at x_eps); false = fixed in the world,
# the scene centre seen from carriage position scene_center_x (mm). Any exposure whose view
# would leave the scene is refused with an error saying by how many px / mm.
center_scene_on_exposure: true
scene_center_x: 60.0

# ---- noise of the long exposure (paper eq. 2-7), on images in [0, 1] ----
# Shot noise: Poisson with lambda photo-electrons at full scale (>= 0; 0 = no shot noise).
shot_noise_lambda: 10000.0
# Read noise: Gaussian standard deviation (>= 0); the paper uses 0.002.
read_noise_sigma: 0.002
# sampled: Poisson(lambda B)/lambda + N(0, sigma^2); alpha: the paper's eq. 5,
# I* = B + alpha sqrt(B/lambda + sigma^2) with alpha ~ N(0,1) per pixel, or one fixed alpha for
# all pixels when noise_alpha_fixed is true.
noise_mode: sampled
noise_alpha_fixed: false
noise_alpha: 1.0
# Seed of every noise draw (0 .. 2^31-1). Each capture's draws depend only on the seed and the
# trajectory id, so a capture renders the same way every time.
seed: 1

# ---- rendering ----
# fast: the sharp view convolved with the PSF of the executed motion; reference: direct
# integration of sub-pixel-shifted views (slow, for checking; the carriage moves at most
# reference_max_step_px (1e-4 .. 1) between views). They agree to ~1e-4 RMS.
render_mode: fast
reference_max_step_px: 0.02

# ---- the short-exposure frame stream (for motion estimation) ----
# What one camera can physically see. second_camera: a separate tracking camera on the carriage
# streams during the move (the settings below; its intrinsics and mount in tracking_camera/,
# config/tracking_camera.yaml), on tracking_camera/image_raw + camera_info; pulse_train: the
# capture camera itself, in trigger-width mode, makes one frame per short trigger pulse of the
# stage driver (trigger/pre_frames, post_frames: none inside the long exposure), on
# stream/image_raw + camera_info; none: no frames.
# Principal point and fy of the capture camera: principal_x / principal_y (default the sensor
# centre) and focal_length_y_px (0 or focal_length_px: it is rendered with square pixels).
stream_mode: second_camera
# Frames at stream_rate Hz (0.1 .. 10000), each a stream_exposure-long exposure (0 .. 1/rate s;
# 0 = sharp) centred on, and stamped with, its own time. stream_span: window = the exposure
# window +- stream_margin seconds (clipped to the move); move = the whole executed move.
# second_camera with span window: each frame is published as soon as the stage's motion slices
# (stage_driver/motion_slice) reach its exposure end, while the move runs. Otherwise, or with
# no or broken slices, the frames come in a burst once the move has ended. Subscribers must be
# able to queue them all (publisher queue: stream_queue_size).
stream_enabled: true
stream_rate: 200.0
stream_exposure: 0.001
stream_span: window
stream_margin: 0.05
stream_queue_size: 2000
# SCHED_FIFO priority of the stream worker (0 .. 98; 0: normal scheduling), so that the long
# exposure's render, the tracker and the restoration do not hold up a frame, as they do not a
# real sensor's. Below the step thread's (realtime_priority, 80). The slices are received at the
# same priority: a thread of their own, and the manager's roscpp network (poll) thread, which
# then stays raised for the whole process. Where the OS does not permit it (no rtprio limit:
# README, real-time set-up) the worker warns once and they run at normal priority (diagnostics:
# stream worker, slices).
stream_realtime_priority: 10
# Noise of the stream frames (the same meaning as above; a short exposure with gain has fewer
# photo-electrons).
stream_shot_noise_lambda: 2000.0
stream_read_noise_sigma: 0.004
stream_noise_mode: sampled
stream_noise_alpha_fixed: false
stream_noise_alpha: 1.0
