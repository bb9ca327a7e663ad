# structured_light sources of the depth layer: scene ray caster, speckle projector + IR simulator, decoder,
# Kinect raw conversion.
target_sources(stereorig PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/scene.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/speckle_projector.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/speckle_render.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/speckle_decode.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/kinect_raw.cpp
)
