cmake_minimum_required(VERSION 3.18)
project(stereorig VERSION 0.1.0 LANGUAGES CXX)

# Layers (see ARCHITECTURE.md): cpp/src/<layer>/ builds into ONE shared core library,
# bindings/ builds the Python extension on top of it.
option(STEREORIG_BUILD_PYTHON "Build the pybind11 extension module" ON)
option(STEREORIG_BUILD_TESTS "Build the GoogleTest unit tests" OFF)
option(STEREORIG_BUILD_BENCHMARKS "Build the C++ benchmark binaries (benchmarks/*.py run them; make bench)" OFF)
option(STEREORIG_SANITIZE "Build with AddressSanitizer + UBSan" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

# ccache makes "edit one .cpp, rebuild" and repeated clean builds cheap.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# AddressSanitizer for memory errors, UBSan for the undefined behaviour ASan cannot see (signed overflow, shifts,
# division by zero, bounds of fixed-size arrays, pointer overflow, bool/enum values, missing returns, vptr).
# UBSan's null and alignment checks are left out: GCC instruments every pointer access with one combined check
# for the two, which made the library's sanitizer build 40 % slower (unity batch 4: 104 s with them, 74 s without,
# 67 s with ASan alone); a null dereference is still reported, by ASan, as a SEGV with its stack.
if(STEREORIG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=null,alignment -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies (Debian 12 packages; see third_party_notes.md) ------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(yaml-cpp REQUIRED)
# Debian's Ceres config links the static libceres.a: it goes PRIVATE into the one core library only.
find_package(Ceres 2.1 REQUIRED)
include(cmake/SimdTargets.cmake)

# ---- install layout: plain `cmake --install` (GNU dirs) or inside the wheel's package folder ---
include(GNUInstallDirs)
if(SKBUILD)
  set(STEREORIG_PKG_DIR "stereorig")
  set(STEREORIG_INSTALL_LIBDIR "${STEREORIG_PKG_DIR}/lib")
  set(STEREORIG_INSTALL_INCLUDEDIR "${STEREORIG_PKG_DIR}/include")
  set(STEREORIG_INSTALL_BINDIR "${STEREORIG_PKG_DIR}/bin")
else()
  set(STEREORIG_INSTALL_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
  set(STEREORIG_INSTALL_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
  set(STEREORIG_INSTALL_BINDIR "${CMAKE_INSTALL_BINDIR}")
endif()
set(STEREORIG_INSTALL_CMAKEDIR "${STEREORIG_INSTALL_LIBDIR}/cmake/stereorig")

if(STEREORIG_BUILD_TESTS)
  enable_testing()
endif()
add_subdirectory(cpp)

if(STEREORIG_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()

# ---- CMake package: find_package(stereorig CONFIG) -> stereorig::stereorig --------------------
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/stereorigConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/stereorigConfig.cmake"
  INSTALL_DESTINATION "${STEREORIG_INSTALL_CMAKEDIR}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/stereorigConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/stereorigConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/stereorigConfigVersion.cmake"
        DESTINATION "${STEREORIG_INSTALL_CMAKEDIR}")
install(EXPORT stereorigTargets NAMESPACE stereorig:: DESTINATION "${STEREORIG_INSTALL_CMAKEDIR}")
