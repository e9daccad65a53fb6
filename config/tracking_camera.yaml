# The second (tracking) camera on the carriage (stream_mode second_camera): its own intrinsics,
# sensor, distance to the scene and mount. Loaded into ~tracking_camera/ of BOTH the mock camera
# (which renders its frames) and the motion estimator (which turns its tracked pixels into mm),
# so they use the same numbers; for a real tracking camera, put its calibration here (fx, fy, cx,
# cy from its camera_info, e.g. camera_calibration's K) and its measured mount. Every key is
# checked at start-up; a bad value stops the node naming the key, its value and the bound.
# Units: px, mm, degrees.
#
# Default: a 640 x 480 camera, fx = fy = 2880 px at 180 mm from the scene: 16 px/mm, twice the
# capture camera's 8 px/mm (config/mock_camera.yaml), so its frames are not the capture camera's.

# Pinhole intrinsics (sensor_msgs/CameraInfo K): fx > 0, fy >= 0 (0 = fx, square pixels), and
# the principal point cx, cy in full-sensor pixels (within the sensor; default its centre).
focal_length_px: 2880.0
focal_length_y_px: 2880.0
principal_x: 319.5
principal_y: 239.5
# Sensor size, px (1 .. 100000), and the ROI read out (all 0: the full sensor).
sensor_width: 640
sensor_height: 480
roi_x: 0
roi_y: 0
roi_width: 0
roi_height: 0
# Its distance to the scene, mm (> 0): its magnification is fx / working_distance_mm px/mm.
working_distance_mm: 180.0
# Direction in ITS image in which the scene content moves when the carriage moves +x, degrees
# in [-360, 360] (0 = +columns, 90 = +rows; the capture camera's key of the same name). A value
# other than the capture camera's is a rotation about the optical axis.
motion_angle_deg: 180.0
# Mount: where its principal point looks on the scene relative to the capture camera's, mm
# (|value| <= 10000): along the carriage's +x, and across the travel (for the default motion
# angle 180: toward +columns and +rows of the capture image; imaging/tracking_camera.hpp).
# The mock renders what it sees there (the scene must cover it: an error says by how much).
offset_along_mm: 5.0
offset_across_mm: 3.0
# ADC bit depth: 8 (published as mono8), 12 or 16 (mono16).
bit_depth: 8
# frame_id of its images and camera_info; the mock publishes a static tf from the capture
# camera's frame_id to it (translation along, across, distance difference; yaw of the angles).
frame_id: tracking_camera
