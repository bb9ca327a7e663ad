# Sources of stereo/geometry, compiled into the one core library.
target_sources(stereorig PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/fundamental.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/fundamental_ransac.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/fundamental_refine.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/essential.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/triangulate.cpp
)
