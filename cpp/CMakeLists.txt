# The core library: every C++ layer compiles into libstereorig.so.
configure_file(include/stereorig/version.h.in "${CMAKE_CURRENT_BINARY_DIR}/include/stereorig/version.h" @ONLY)

add_library(stereorig SHARED
  src/core/error.cpp
  src/core/atomic_file.cpp
  src/core/parallel.cpp
  src/core/eigen_decompositions.cpp
  src/camera/models.cpp
  src/camera/camera_model.cpp
  src/camera/rotation.cpp
  src/camera/undistort.cpp
  src/camera/io.cpp
  src/camera/io_files.cpp
  src/camera/io_nesting.cpp
  src/camera/io_numbers.cpp
  src/camera/io_checks.cpp
  src/camera/io_yaml.cpp
  src/camera/io_ros.cpp
  src/camera/io_opencv.cpp
  src/camera/io_tree_yaml.cpp
  src/camera/io_tree_xml.cpp
  src/camera/io_tree_values.cpp
  src/camera/io_kalibr.cpp
  src/image/color.cpp
  src/image/image_io.cpp
)
add_library(stereorig::stereorig ALIAS stereorig)
# Each later layer lists its own sources (target_sources) in cpp/src/<layer>/CMakeLists.txt.
add_subdirectory(src/calib)
add_subdirectory(src/stereo)
add_subdirectory(src/devices)
add_subdirectory(src/depth)
# Unity build: the library's sources compile in batches, so Eigen, OpenCV and the standard headers are parsed
# (and common templates instantiated) once per batch instead of once per file: a fresh build is the bulk of a
# fresh `make test`. Off (-DSTEREORIG_UNITY_BUILD=OFF) rebuilds only the edited file, for long edit loops. The
# SIMD kernels re-include themselves per target (Highway's foreach_target) and a few files carry their own
# compiler flags: those compile alone.
option(STEREORIG_UNITY_BUILD "Compile the core library's sources in batches" ON)
if(STEREORIG_UNITY_BUILD)
  set_target_properties(stereorig PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  set_source_files_properties(
    src/stereo/sgm/kernels.cpp src/stereo/block_kernels.cpp src/depth/registration_kernels.cpp
    src/devices/yuv422_kernels.cpp src/depth/structured_light/local_contrast.cpp src/core/eigen_decompositions.cpp
    PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
target_include_directories(stereorig PUBLIC
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>"
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>"
  "$<INSTALL_INTERFACE:${STEREORIG_INSTALL_INCLUDEDIR}>")
target_compile_options(stereorig PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(stereorig
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc
  PRIVATE opencv_imgcodecs opencv_calib3d yaml-cpp Ceres::ceres)
set_target_properties(stereorig PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})

install(TARGETS stereorig EXPORT stereorigTargets
  LIBRARY DESTINATION "${STEREORIG_INSTALL_LIBDIR}"
  ARCHIVE DESTINATION "${STEREORIG_INSTALL_LIBDIR}"
  RUNTIME DESTINATION "${STEREORIG_INSTALL_BINDIR}")
install(DIRECTORY include/stereorig DESTINATION "${STEREORIG_INSTALL_INCLUDEDIR}" FILES_MATCHING PATTERN "*.h")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/include/stereorig/version.h"
        DESTINATION "${STEREORIG_INSTALL_INCLUDEDIR}/stereorig")

if(STEREORIG_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(STEREORIG_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
