image_width: 640
image_height: 480
camera_name: left
camera_matrix:
  rows: 3
  cols: 3
  data: [532.79999999999995, 0.0, 342.5, 0.0, 532.89999999999998, 233.90000000000001, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.28100000000000003, 0.0253, 0.0011999999999999999, -0.00012999999999999999, 0.16]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [532.79999999999995, 0.0, 342.5, 0.0, 0.0, 532.89999999999998, 233.90000000000001, 0.0, 0.0, 0.0, 1.0, 0.0]
