# Benchmarks: plain executables, not tests; benchmarks/*.py run them (make bench).
add_executable(bench_camera bench_camera.cpp)
target_link_libraries(bench_camera PRIVATE stereorig opencv_calib3d opencv_imgcodecs opencv_imgproc opencv_core)
target_compile_options(bench_camera PRIVATE -Wall -Wextra -Wpedantic)
# Debian's opencv-doc ships left_intrinsics.yml there; bench_camera --data DIR overrides it.
target_compile_definitions(bench_camera PRIVATE STEREORIG_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")

# Stereo matchers vs OpenCV's StereoSGBM (every mode) and StereoBM: benchmarks/stereo.py runs it.
add_executable(bench_sgm bench_sgm.cpp)
target_link_libraries(bench_sgm PRIVATE stereorig opencv_calib3d opencv_imgcodecs opencv_imgproc opencv_core)
target_compile_options(bench_sgm PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(bench_sgm PRIVATE STEREORIG_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data"
  STEREORIG_STEREO_DATA="${PROJECT_SOURCE_DIR}/tests/data/middlebury")

# Calibration solve vs cv::calibrateCamera on the same corners: benchmarks/calibration.py runs it.
add_executable(bench_calibration bench_calibration.cpp)
target_link_libraries(bench_calibration PRIVATE stereorig opencv_calib3d opencv_imgcodecs opencv_imgproc opencv_core)
target_compile_options(bench_calibration PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(bench_calibration PRIVATE STEREORIG_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
# Corner accuracy through cv::calibrateCamera: OpenCV's sample pipeline vs our refiner variants vs Detect().
add_executable(bench_detect bench_detect.cpp)
target_link_libraries(bench_detect PRIVATE stereorig opencv_calib3d opencv_imgcodecs opencv_imgproc opencv_core)
target_include_directories(bench_detect PRIVATE "${PROJECT_SOURCE_DIR}/cpp/src/calib")  # internal refiner variants
target_compile_options(bench_detect PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(bench_detect PRIVATE STEREORIG_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
# Robust fundamental matrix: our LO-RANSAC vs cv::findFundamentalMat on synthetic scenes (time, recall, Sampson).
add_executable(bench_epipolar bench_epipolar.cpp)
target_link_libraries(bench_epipolar PRIVATE stereorig opencv_calib3d opencv_core)
target_include_directories(bench_epipolar PRIVATE "${PROJECT_SOURCE_DIR}/cpp/tests/stereo")  # two_view_scene.h
target_compile_options(bench_epipolar PRIVATE -Wall -Wextra -Wpedantic)

# Stereo calibration + rectification: OpenCV's stereo_calib sample vs ours, one corner yardstick.
add_executable(bench_stereo_calibration bench_stereo_calibration.cpp)
target_link_libraries(bench_stereo_calibration PRIVATE opencv_calib3d opencv_imgcodecs opencv_imgproc opencv_core)
target_compile_options(bench_stereo_calibration PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(bench_stereo_calibration PRIVATE STEREORIG_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
# cv::stereoCalibrate on the IR + colour corners of benchmarks/_depth_calibration_table.py (depth-camera extrinsics).
add_executable(bench_depth_calibration bench_depth_calibration.cpp)
target_link_libraries(bench_depth_calibration PRIVATE opencv_calib3d opencv_core)
target_compile_options(bench_depth_calibration PRIVATE -Wall -Wextra -Wpedantic)
# Frame-set delivery in C++ (the floor for benchmarks/devices.py's Python loop on the same recording).
add_executable(bench_devices bench_devices.cpp)
target_link_libraries(bench_devices PRIVATE stereorig)
target_compile_options(bench_devices PRIVATE -Wall -Wextra -Wpedantic)
# Speckle decoding (structured light) vs OpenCV StereoBM / StereoSGBM: benchmarks/structured_light.py runs it.
add_executable(bench_structured_light bench_structured_light.cpp)
target_link_libraries(bench_structured_light PRIVATE stereorig opencv_calib3d opencv_imgproc opencv_core)
target_compile_options(bench_structured_light PRIVATE -Wall -Wextra -Wpedantic)
# V4L2 capture + decode, ours vs OpenCV's VideoCapture (CAP_V4L2): benchmarks/v4l2.py runs it inside the VM.
find_package(OpenCV 4 QUIET COMPONENTS videoio)
if(OpenCV_videoio_FOUND OR TARGET opencv_videoio)
  add_executable(bench_v4l2 bench_v4l2.cpp)
  target_link_libraries(bench_v4l2 PRIVATE stereorig opencv_videoio opencv_imgproc opencv_core)
  target_include_directories(bench_v4l2 PRIVATE "${PROJECT_SOURCE_DIR}/cpp/src")  # devices/v4l2/v4l2_decode.h
  target_compile_options(bench_v4l2 PRIVATE -Wall -Wextra -Wpedantic)
endif()
