# Sources of the stereo layer, compiled into the one core library.
# Google Highway (Debian libhwy-dev) provides the SIMD kernels with run-time dispatch; PRIVATE: no Highway
# type appears in a public header.
find_package(HWY 1.0 CONFIG QUIET NAMES hwy HWY)
if(NOT TARGET hwy::hwy)
  find_package(hwy 1.0 CONFIG REQUIRED)
endif()
target_sources(stereorig PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/sgm/kernels.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/match_common.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sgm.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/block_matcher.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/block_kernels.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/reproject.cpp
)
# Internal headers are included as "stereo/..." from cpp/src.
target_include_directories(stereorig PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(stereorig PRIVATE hwy::hwy)

# Two-view geometry (epipolar, triangulation) and rectification keep their own source lists.
add_subdirectory(geometry)
add_subdirectory(rectify)
