# The depth layer: depth images to point clouds, RGB-D registration, the depth error model (this folder),
# structured-light simulation and decoding (structured_light/), depth-camera calibration (calibration/).
# It sits above camera/, calib/ and stereo/ and uses them; devices/ does not depend on it.
target_sources(stereorig PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/depth_image.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/point_cloud.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/point_cloud_normals.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cloud_file.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/ply_writer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pcd_writer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/registration.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/registration_kernels.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/error_model.cpp
)
# The SIMD colour sampling must round as the scalar general path does: no fused multiply-adds on any target.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/registration_kernels.cpp TARGET_DIRECTORY stereorig
                            PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off")
add_subdirectory(structured_light)
add_subdirectory(calibration)
