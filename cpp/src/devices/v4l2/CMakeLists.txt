# V4L2 backend (v4l2://): Linux only, needs nothing but the kernel headers (linux/videodev2.h). Decoding uses
# OpenCV (imgproc for Bayer and colour order, imgcodecs for MJPEG), already linked to stereorig. See README.md.
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  message(STATUS "stereorig: not Linux, no v4l2:// backend")
  return()
endif()
include(CheckIncludeFileCXX)
check_include_file_cxx(linux/videodev2.h STEREORIG_HAVE_VIDEODEV2_H)
if(NOT STEREORIG_HAVE_VIDEODEV2_H)
  message(STATUS "stereorig: linux/videodev2.h not found (linux-libc-dev), no v4l2:// backend")
  return()
endif()
message(STATUS "stereorig: building the v4l2:// backend")
target_sources(stereorig PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/v4l2_decode.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/v4l2_formats.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/v4l2_enumerate.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/v4l2_controls.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/v4l2_inputs.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/v4l2_device.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/v4l2_backend.cpp
)
target_compile_definitions(stereorig PRIVATE STEREORIG_HAVE_V4L2)
find_package(Threads REQUIRED)
target_link_libraries(stereorig PRIVATE Threads::Threads)
# cpp/tests/devices builds the decoder tests only with this backend.
set_property(GLOBAL PROPERTY STEREORIG_V4L2_BACKEND ON)
