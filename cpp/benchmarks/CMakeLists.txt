# Benchmarks: plain executables, not tests; benchmarks/*.py run them (make bench).
add_executable(bench_camera bench_camera.cpp)
target_link_libraries(bench_camera PRIVATE stereorig opencv_calib3d opencv_imgcodecs opencv_imgproc opencv_core)
target_compile_options(bench_camera PRIVATE -Wall -Wextra -Wpedantic)
# Debian's opencv-doc ships left_intrinsics.yml there; bench_camera --data DIR overrides it.
target_compile_definitions(bench_camera PRIVATE STEREORIG_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
