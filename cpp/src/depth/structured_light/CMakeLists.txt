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
# The per-pixel step vectorizes only without errno for sqrt (its argument is never negative) and without
# assuming trapping floating-point exceptions (none are enabled): the same IEEE results either way.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/local_contrast.cpp TARGET_DIRECTORY stereorig
                              PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
endif()
# Under the sanitizers (-O1) GCC leaves Eigen's 3x3 products in the ray caster as calls, and the simulator casts
# ten rays per pixel: the tests that render scenes took 2-3x longer there. These three files compile at -O2
# in that tree (the sanitizers' checks are the same).
if(STEREORIG_SANITIZE)
  set_source_files_properties(
    ${CMAKE_CURRENT_SOURCE_DIR}/scene.cpp ${CMAKE_CURRENT_SOURCE_DIR}/speckle_render.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/speckle_projector.cpp TARGET_DIRECTORY stereorig
    PROPERTIES COMPILE_OPTIONS "-O2" SKIP_UNITY_BUILD_INCLUSION ON)
endif()
