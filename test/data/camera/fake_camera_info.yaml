# A calibration for the Aravis Fake camera at 320 x 240 (test/aravis_camera.test checks that
# camera/camera_info carries it: camera_info_manager, ~camera_info_url). Made-up numbers.
image_width: 320
image_height: 240
camera_name: erfinv_camera
camera_matrix:
  rows: 3
  cols: 3
  data: [400.0, 0.0, 160.5, 0.0, 401.0, 120.5, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.1, 0.01, 0.0, 0.0, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [400.0, 0.0, 160.5, 0.0, 0.0, 401.0, 120.5, 0.0, 0.0, 0.0, 1.0, 0.0]
