# Sources of stereo/rectify, compiled into the one core library.
target_sources(stereorig PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/calibrated_rectify.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/uncalibrated_rectify.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/stereo_rectifier.cpp
)
