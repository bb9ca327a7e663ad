# Device-layer tests: the shared core here; each backend appends its own tests below.
stereorig_add_test(test_device_core)
# The core tests include internal headers (devices/...).
target_include_directories(test_device_core PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
# The 4:2:2 SIMD kernels on every Highway target (hwy::SetSupportedTargetsForTest).
stereorig_add_test(test_yuv422_kernels)
target_include_directories(test_yuv422_kernels PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src ${PROJECT_SOURCE_DIR}/cpp/tests)
find_package(HWY 1.0 CONFIG QUIET NAMES hwy HWY)
target_link_libraries(test_yuv422_kernels PRIVATE hwy::hwy)
stereorig_add_test(test_playback)
target_include_directories(test_playback PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
stereorig_add_test(test_stereo_rig)
target_include_directories(test_stereo_rig PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)

# Debian's OpenNI2 drivers and libfreenect leak at shutdown, from modules already unloaded (so no suppression can
# name them). Under the sanitizers, the tests that load those stacks keep every memory-error check but not the
# leak check; our own code's leaks are still checked by the tests above and every other suite.
set(_driver_test_props)
if(STEREORIG_SANITIZE)
  set(_driver_test_props ENVIRONMENT_MODIFICATION "ASAN_OPTIONS=string_append::detect_leaks=0")
endif()

# libfreenect backend: replayed by fakenect (a drop-in libfreenect.so.0.5 picked by LD_LIBRARY_PATH) from dump
# folders the tests write. Every test runs in its own process: fakenect plays one dump per process.
get_property(_stereorig_fakenect_dir GLOBAL PROPERTY STEREORIG_FAKENECT_DIR)
if(_stereorig_fakenect_dir)
  add_executable(test_freenect test_freenect.cpp)
  target_link_libraries(test_freenect PRIVATE stereorig GTest::gtest_main)
  gtest_discover_tests(test_freenect DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "LD_LIBRARY_PATH=${_stereorig_fakenect_dir}" TIMEOUT 60 ${_driver_test_props})
  add_executable(test_freenect_real test_freenect_real.cpp)
  target_link_libraries(test_freenect_real PRIVATE stereorig GTest::gtest_main)
  gtest_discover_tests(test_freenect_real DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 ${_driver_test_props})
elseif(TARGET PkgConfig::FREENECT)
  message(WARNING "libfreenect found without fakenect: the freenect backend's tests are not built")
endif()

# OpenNI2 backend: Debian's libOpenNI2 loads the drivers of a private tree (a copy of libOpenNI2.so.0 with
# OpenNI2/Drivers/ holding DummyDevice, OniFile and our virtual camera) that LD_LIBRARY_PATH puts first.
get_property(_stereorig_openni2_tree GLOBAL PROPERTY STEREORIG_OPENNI2_TREE)
if(_stereorig_openni2_tree)
  get_property(_stereorig_openni2_src GLOBAL PROPERTY STEREORIG_OPENNI2_SOURCE_DIR)
  foreach(_t test_openni2_vcam test_openni2_dummy test_openni2_playback)
    add_executable(${_t} ${_t}.cpp)
    target_link_libraries(${_t} PRIVATE stereorig GTest::gtest_main opencv_core)
    target_include_directories(${_t} PRIVATE ${_stereorig_openni2_src})  # virtual_camera/scene.h
    add_dependencies(${_t} stereorig_openni2_tree)
    gtest_discover_tests(${_t} DISCOVERY_TIMEOUT 60
      PROPERTIES ENVIRONMENT "LD_LIBRARY_PATH=${_stereorig_openni2_tree}" TIMEOUT 30 ${_driver_test_props})
  endforeach()
  # Against the system's OpenNI2 and drivers: a real camera when one is plugged in.
  # Not under the sanitizers: Debian's system driver set includes libPSLink, whose oniDriverDestroy double-frees
  # at oniShutdown (AddressSanitizer reports it inside libPSLink). The normal test run covers this file.
  if(NOT STEREORIG_SANITIZE)
    add_executable(test_openni2_real test_openni2_real.cpp)
    target_link_libraries(test_openni2_real PRIVATE stereorig GTest::gtest_main)
    gtest_discover_tests(test_openni2_real DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
  endif()
endif()

# V4L2 backend: the decoders and parsers run anywhere; streaming is tested against the kernel's vivid driver in
# a VM (tests/test_v4l2.py, scripts/v4l2_vm).
get_property(_stereorig_v4l2_backend GLOBAL PROPERTY STEREORIG_V4L2_BACKEND)
if(_stereorig_v4l2_backend)
  add_executable(test_v4l2_decode test_v4l2_decode.cpp)
  target_link_libraries(test_v4l2_decode PRIVATE stereorig GTest::gtest_main opencv_imgcodecs opencv_imgproc)
  target_include_directories(test_v4l2_decode PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
  # Its ListDevices() loads OpenNI2: under the sanitizers, from the private tree (no libPSLink, see above).
  set(_v4l2_props)
  if(STEREORIG_SANITIZE AND _stereorig_openni2_tree)
    set(_v4l2_props PROPERTIES ENVIRONMENT "LD_LIBRARY_PATH=${_stereorig_openni2_tree}" ${_driver_test_props})
    add_dependencies(test_v4l2_decode stereorig_openni2_tree)
  endif()
  gtest_discover_tests(test_v4l2_decode DISCOVERY_TIMEOUT 60 ${_v4l2_props})
endif()
