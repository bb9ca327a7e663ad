%YAML:1.0
---
image_width: 640
image_height: 480
camera_name: left
distortion_model: plumb_bob
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.3279999999999995e+02, 0., 3.4250000000000000e+02, 0.,
       5.3289999999999998e+02, 2.3390000000000001e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -2.8100000000000003e-01, 2.5300000000000000e-02,
       1.1999999999999999e-03, -1.2999999999999999e-04,
       1.6000000000000000e-01 ]
