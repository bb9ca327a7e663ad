# GoogleTest unit tests; several compare against OpenCV's own C++ functions (an independent implementation).
find_package(GTest REQUIRED)
include(GoogleTest)

# Under the sanitizers the library is built with ASan + UBSan and so are the tests' own files, except UBSan's
# checks of the test code itself: those nearly doubled the test files' compile time (the library's code, headers
# included, is checked where the library compiles it).
#
# COST (optional): ctest -j starts the tests of higher cost first. A fresh tree has no timing history, and without
# it ctest runs in declaration order, which put the longest image tests (declared last) at the end, one core
# idle while they finished.
# The settings every test file compiles with; the precompiled header below is built with exactly these.
function(stereorig_test_settings target)
  target_link_libraries(${target} PRIVATE stereorig GTest::gtest_main opencv_calib3d opencv_imgcodecs opencv_imgproc)
  target_compile_definitions(${target} PRIVATE STEREORIG_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/cpp/tests)  # sanitizer_scale.h
  if(STEREORIG_SANITIZE)
    target_compile_definitions(${target} PRIVATE STEREORIG_SANITIZER_BUILD)
    target_compile_options(${target} PRIVATE -fno-sanitize=undefined)
  endif()
endfunction()

# One precompiled header for every test: GoogleTest, Eigen and OpenCV are parsed once per build instead of once per
# test file. The tests reuse it (REUSE_FROM); a test whose own flags differ (extra definitions) compiles without it,
# as GCC ignores a precompiled header that does not match.
add_library(stereorig_test_pch OBJECT test_pch.cpp)
stereorig_test_settings(stereorig_test_pch)
target_precompile_headers(stereorig_test_pch PRIVATE
  <gtest/gtest.h> <Eigen/Core> <Eigen/Dense> <opencv2/core.hpp> <opencv2/imgproc.hpp>
  <algorithm> <cmath> <cstdint> <memory> <random> <string> <vector>)

function(stereorig_add_test name)
  cmake_parse_arguments(ARG "" "COST" "" ${ARGN})
  add_executable(${name} ${name}.cpp)
  stereorig_test_settings(${name})
  target_precompile_headers(${name} REUSE_FROM stereorig_test_pch)
  if(ARG_COST)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES COST ${ARG_COST})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

stereorig_add_test(test_models)
stereorig_add_test(test_rotation)
stereorig_add_test(test_undistort)
stereorig_add_test(test_io)
stereorig_add_test(test_atomic_file)
stereorig_add_test(test_parallel)

# Later layers keep their tests in their own folder (cpp/tests/<layer>/).
add_subdirectory(calib)
add_subdirectory(stereo)
add_subdirectory(devices)
add_subdirectory(depth)
