# The Python extension stereorig._core: one translation unit per C++ module, linked to the core library.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)  # before pybind11 (known trap)
find_package(pybind11 2.12 CONFIG REQUIRED)
# pybind11_add_module's LTO (Release) stays on: the 17 files instantiate the same pybind11 templates, and LTO
# optimizes them once at link time. Without it the bindings took 230 s of CPU to compile instead of 150.

pybind11_add_module(_core MODULE
  module.cpp
  errors.cpp
  core_files.cpp
  new_guard.cpp
  arrays.cpp
  camera.cpp
  io.cpp
  image.cpp
  calib.cpp
  calib_detect.cpp
  calib_stereo.cpp
  stereo.cpp
  stereo_geometry.cpp
  stereo_rectify.cpp
  devices.cpp
  devices_color.cpp
  depth.cpp
  depth_structured_light.cpp
  depth_calibration.cpp
)
target_link_libraries(_core PRIVATE stereorig)
# The files in batches of six: pybind11's headers and templates are compiled once per batch (measured: 113 s
# of CPU for the files one by one, 42 s in batches; the LTO link takes the same time).
if(STEREORIG_UNITY_BUILD)
  set_target_properties(_core PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
endif()
target_compile_definitions(_core PRIVATE STEREORIG_VERSION_INFO="${PROJECT_VERSION}")
if(SKBUILD)
  # The wheel holds lib/libstereorig.so beside the package.
  set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/lib")
  install(TARGETS _core LIBRARY DESTINATION "${STEREORIG_PKG_DIR}")
else()
  set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../../..:${CMAKE_INSTALL_PREFIX}/${STEREORIG_INSTALL_LIBDIR}")
endif()
