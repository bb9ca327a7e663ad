# playback:// — replays the portable recording format (stereorig/devices/recording.h) through the device API.
# Needs only OpenCV's PNG codec, so it is always built.
target_sources(stereorig PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/recording_index.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/playback_device.cpp
)
target_compile_definitions(stereorig PRIVATE STEREORIG_HAVE_PLAYBACK)
