# Sources of the calib layer, compiled into the one core library.
target_sources(stereorig PRIVATE
  homography.cpp
  zhang.cpp
  parameter_mask.cpp
  normal_equations.cpp
  calibrate.cpp
  board_plane_refine.cpp
  stereo_calibrate.cpp
)
# Targets and corner detection (ChArUco through OpenCV contrib's aruco, kept out of the public headers).
find_package(OpenCV 4 REQUIRED COMPONENTS aruco)
target_sources(stereorig PRIVATE
  target.cpp
  corner_refine.cpp
  grid_geometry.cpp
  detect_image.cpp
  detect_chessboard.cpp
  detect_charuco.cpp
  detect_many.cpp
)
target_link_libraries(stereorig PRIVATE opencv_aruco)
