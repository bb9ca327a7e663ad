# GoogleTest unit tests; several compare against OpenCV's own C++ functions (an independent implementation).
find_package(GTest REQUIRED)
include(GoogleTest)

# What every test compiles with. stereorig_test_pch owns one precompiled header of the headers nearly every test
# file includes (GoogleTest, Eigen, OpenCV): each test file parsed them again, twice per `make test` (release and
# sanitizer trees).
function(stereorig_test_settings name)
  target_link_libraries(${name} PRIVATE stereorig GTest::gtest_main opencv_calib3d opencv_imgcodecs opencv_imgproc)
  target_compile_definitions(${name} PRIVATE STEREORIG_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/cpp/tests)  # sanitizer_scale.h
  if(STEREORIG_SANITIZE)
    target_compile_definitions(${name} PRIVATE STEREORIG_SANITIZER_BUILD)
  endif()
endfunction()

# An executable like the tests (the same -fPIE), with no test of its own: gtest_main runs zero tests.
add_executable(stereorig_test_pch test_pch.cpp)
stereorig_test_settings(stereorig_test_pch)
target_precompile_headers(stereorig_test_pch PRIVATE
  <gtest/gtest.h> <Eigen/Dense> <opencv2/core.hpp> <opencv2/imgproc.hpp> <opencv2/calib3d.hpp>
  <algorithm> <cmath> <random> <string> <vector>)

function(stereorig_add_test name)
  add_executable(${name} ${name}.cpp)
  stereorig_test_settings(${name})
  target_precompile_headers(${name} REUSE_FROM stereorig_test_pch)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

stereorig_add_test(test_models)
stereorig_add_test(test_rotation)
stereorig_add_test(test_undistort)
stereorig_add_test(test_io)

# Later layers keep their tests in their own folder (cpp/tests/<layer>/).
add_subdirectory(calib)
add_subdirectory(stereo)
add_subdirectory(devices)
add_subdirectory(depth)
