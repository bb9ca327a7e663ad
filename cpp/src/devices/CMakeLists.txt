# The device layer: one API (stereorig/devices/device.h) over every camera backend. Driver headers stay in
# this folder. Each backend folder adds its sources and defines STEREORIG_HAVE_<BACKEND> when its library
# is found; OpenDevice names the missing library otherwise.
target_sources(stereorig PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/device.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/registry.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/uri.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/options.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/frame_assembler.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/frames.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/color_convert.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/yuv422_kernels.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/directory_recorder.cpp
)
# Internal headers are included as "devices/..." from cpp/src.
target_include_directories(stereorig PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)

add_subdirectory(openni2)
add_subdirectory(freenect)
add_subdirectory(v4l2)
add_subdirectory(playback)
add_subdirectory(rig)
