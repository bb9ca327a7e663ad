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
function(stereorig_add_test name)
  cmake_parse_arguments(ARG "" "COST" "" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE stereorig GTest::gtest_main opencv_calib3d opencv_imgcodecs opencv_imgproc)
  target_compile_definitions(${name} PRIVATE STEREORIG_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/cpp/tests)  # sanitizer_scale.h
  if(STEREORIG_SANITIZE)
    target_compile_definitions(${name} PRIVATE STEREORIG_SANITIZER_BUILD)
    target_compile_options(${name} PRIVATE -fno-sanitize=undefined)
  endif()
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
