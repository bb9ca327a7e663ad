# structured_light sources of the depth layer: scene ray caster, speckle projector + IR simulator, decoder,
# Kinect raw conversion.
target_sources(stereorig PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/scene.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/speckle_projector.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/speckle_render.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/speckle_decode.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/local_contrast.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/kinect_raw.cpp
)
# sqrt without errno, so the per-pixel step vectorizes (its argument is never negative).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/local_contrast.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
endif()
