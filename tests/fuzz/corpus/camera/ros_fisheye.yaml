image_width: 640
image_height: 480
camera_name: ""
camera_matrix:
  rows: 3
  cols: 3
  data: [532.79999999999995, 0.0, 342.5, 0.0, 532.89999999999998, 233.90000000000001, 0.0, 0.0, 1.0]
distortion_model: equidistant
distortion_coefficients:
  rows: 1
  cols: 4
  data: [0.10000000000000001, -0.02, 0.0030000000000000001, -0.00040000000000000002]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [532.79999999999995, 0.0, 342.5, 0.0, 0.0, 532.89999999999998, 233.90000000000001, 0.0, 0.0, 0.0, 1.0, 0.0]
