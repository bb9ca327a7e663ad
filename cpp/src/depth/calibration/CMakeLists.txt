# calibration sources of the depth layer: IR images, depth correction, IR + colour extrinsics, the calibration folder.
target_sources(stereorig PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/ir_image.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/depth_correction.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/depth_camera_calibrate.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/depth_calibration_io.cpp
)
