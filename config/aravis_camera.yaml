# The Aravis camera (erfinv_stage/AravisCameraNodelet, private namespace ~): a GenICam camera
# (GigE Vision, USB3 Vision) hardware-triggered by the stage driver. Every key is checked at
# start-up; a value the camera refuses stops the nodelet with an error naming the camera's
# feature, the value and what the camera allows (e.g. "camera feature PixelFormat = 'Mono12' is
# invalid: the camera allows one of Mono8, Mono16"). Which cameras there are: arv-tool-0.8
# (Debian package aravis-tools-cli), or start the nodelet with a wrong camera_id: its error lists
# the cameras found.

# ---- which camera ----
# Aravis device id ("Vendor-Model-Serial", e.g. "XIMEA GmbH-MC023MG-SY-12345678"), its IP address
# (GigE Vision), or its serial number; "" opens the first camera found. A camera that is not
# there is retried every reconnect_period (diagnostics ERROR meanwhile), as is a lost one.
camera_id: ""
enable_fake_interface: false   # Aravis's in-library Fake camera "Fake_1" (tests and demos only)
reconnect_period: 1.0          # s, (0.05, 60]
health_period: 1.0             # s: a temperature (or Width) read; a failed read means lost

# ---- image ----
pixel_format: Mono8            # Mono8 -> mono8, Mono16 -> mono16, Mono12 -> mono16 shifted << 4
width: 0                       # px; 0: the largest the camera allows at the offset
height: 0
offset_x: 0                    # px, region of interest
offset_y: 0
frame_id: camera               # header.frame_id (the stage driver's camera frame)
camera_name: erfinv_camera     # camera_info_manager's name (checked against the calibration file)
# camera_info_manager URL of the calibration (camera_calibration's YAML), e.g.
# file:///home/lab/.ros/camera_info/erfinv_camera.yaml; it must be for the width x height streamed
# (a mismatch is warned at connection). "": uncalibrated (camera_info carries the size only).
camera_info_url: ""
buffer_count: 8                # buffers in the stream's pool, [2, 256]

# ---- exposure: must match the stage driver's trigger_mode (config/str4_stage.yaml) ----
# TriggerWidth: the trigger pulse is the exposure (driver trigger_mode: width, the default: the
# exposure window of the plan exactly). Timed: the camera exposes exposure_time_us from the edge
# (driver trigger_mode: edge; set exposure_time_us to the plan's tau). "": leave the camera's
# (cameras without an ExposureMode feature, e.g. Aravis's Fake, expose Timed).
exposure_mode: TriggerWidth
exposure_time_us: 0.0          # ExposureTime or ExposureTimeAbs, us; 0: leave (dynamic_reconfigure)
gain: 0.0                      # Gain, GainRaw or GainAbs in the camera's unit; -1: leave (dyn. reconf.)

# ---- trigger ----
trigger_mode: "On"             # On: one frame per trigger; Off: free running (quoted: YAML's on is true)
trigger_source: Line0          # the opto-isolated input the driver's trigger line is wired to, or Software
trigger_activation: RisingEdge # TriggerWidth wants LevelHigh on most cameras (see the README); "": leave
# Software source only: send a software trigger when the driver announces an exposure
# (stage_driver/exposure): a rehearsal without the trigger line, and the Fake camera.
trigger_on_exposure: false

# ---- stamps ----
# A frame whose trigger the driver announced (ExposureEvent) is stamped with the exposure start;
# it must arrive within frame_latency_max after the exposure end (else the trigger counts as
# missed). A hardware-triggered frame waits up to event_wait for the event (the driver announces
# after the move). Other frames: the camera timestamp mapped to the host clock by a fit over the
# last offset_window frames: the offset, and the clock rate once they span 10 s or more (its
# residual is in the diagnostics).
frame_latency_max: 1.0         # s, (0.001, 60]
event_wait: 5.0                # s, [0, 600]: longer than the longest move after its exposure
offset_window: 64              # frames, [2, 100000]
