<?xml version="1.0"?>
<opencv_storage>
<image_width>640</image_width>
<image_height>480</image_height>
<camera_name>left</camera_name>
<distortion_model>plumb_bob</distortion_model>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    5.3279999999999995e+02 0. 3.4250000000000000e+02 0.
    5.3289999999999998e+02 2.3390000000000001e+02 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>5</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    -2.8100000000000003e-01 2.5300000000000000e-02
    1.1999999999999999e-03 -1.2999999999999999e-04
    1.6000000000000000e-01</data></distortion_coefficients>
</opencv_storage>
