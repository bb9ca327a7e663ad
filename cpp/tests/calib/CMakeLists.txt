# GoogleTest units of the calib layer (stereorig_add_test from cpp/tests/CMakeLists.txt).
stereorig_add_test(test_calibrate)
stereorig_add_test(test_detect)
target_link_libraries(test_detect PRIVATE opencv_aruco)  # renders ChArUco boards with OpenCV's own drawing
stereorig_add_test(test_stereo_calibrate)
