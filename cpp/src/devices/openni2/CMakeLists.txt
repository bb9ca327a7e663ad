# OpenNI2 backend (Debian libopenni2-dev) and the stereorig virtual camera, an OpenNI2 driver of our own
# (libStereorigVirtualCamera.so). See README.md in this folder.
find_path(STEREORIG_OPENNI2_INCLUDE_DIR OniCAPI.h PATH_SUFFIXES openni2)
find_library(STEREORIG_OPENNI2_LIBRARY NAMES OpenNI2)
if(NOT STEREORIG_OPENNI2_INCLUDE_DIR OR NOT STEREORIG_OPENNI2_LIBRARY)
  message(STATUS "OpenNI2 not found (libopenni2-dev): the openni2 backend is not built")
  return()
endif()
message(STATUS "OpenNI2 backend: ${STEREORIG_OPENNI2_LIBRARY}")

target_sources(stereorig PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/openni2_backend.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/openni2_device.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/openni2_formats.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/openni2_runtime.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/openni2_thread.cpp
)
target_include_directories(stereorig SYSTEM PRIVATE ${STEREORIG_OPENNI2_INCLUDE_DIR})
target_link_libraries(stereorig PRIVATE ${STEREORIG_OPENNI2_LIBRARY})
target_compile_definitions(stereorig PRIVATE STEREORIG_HAVE_OPENNI2)

# ---- the virtual camera driver: loaded by OpenNI2 from <dir of libOpenNI2.so.0>/OpenNI2/Drivers ----------
find_package(Threads REQUIRED)
add_library(stereorig_virtual_camera MODULE
  virtual_camera/vcam_driver.cpp
  virtual_camera/vcam_stream.cpp
)
# Debian's OpenNI2 loads every "lib*.so.0" of its driver folder (upstream: "lib*.so").
set_target_properties(stereorig_virtual_camera PROPERTIES
  OUTPUT_NAME StereorigVirtualCamera PREFIX "lib" SUFFIX ".so.0"
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(stereorig_virtual_camera PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(stereorig_virtual_camera SYSTEM PRIVATE ${STEREORIG_OPENNI2_INCLUDE_DIR})
target_compile_options(stereorig_virtual_camera PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(stereorig_virtual_camera PRIVATE Threads::Threads)
install(TARGETS stereorig_virtual_camera LIBRARY DESTINATION "${STEREORIG_INSTALL_LIBDIR}/openni2/Drivers")

# ---- tests: a private OpenNI2 tree (libOpenNI2.so.0 + OpenNI2/Drivers/) picked by LD_LIBRARY_PATH -------
if(STEREORIG_BUILD_TESTS)
  get_filename_component(_oni_library "${STEREORIG_OPENNI2_LIBRARY}" REALPATH)
  get_filename_component(_oni_dir "${_oni_library}" DIRECTORY)
  set(_tree "${CMAKE_BINARY_DIR}/openni2_tree")
  set(_drivers "${_oni_dir}/OpenNI2/Drivers")
  add_custom_target(stereorig_openni2_tree ALL
    COMMAND ${CMAKE_COMMAND} -E make_directory "${_tree}/OpenNI2/Drivers"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${_oni_library}" "${_tree}/libOpenNI2.so.0"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${_drivers}/libDummyDevice.so.0" "${_tree}/OpenNI2/Drivers/libDummyDevice.so.0"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${_drivers}/libOniFile.so.0" "${_tree}/OpenNI2/Drivers/libOniFile.so.0"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "$<TARGET_FILE:stereorig_virtual_camera>"
            "${_tree}/OpenNI2/Drivers/libStereorigVirtualCamera.so.0"
    COMMENT "Private OpenNI2 tree for the tests: ${_tree}"
    VERBATIM)
  add_dependencies(stereorig_openni2_tree stereorig_virtual_camera)
  # cpp/tests/devices/CMakeLists.txt builds the OpenNI2 tests when this is set.
  set_property(GLOBAL PROPERTY STEREORIG_OPENNI2_TREE "${_tree}")
  set_property(GLOBAL PROPERTY STEREORIG_OPENNI2_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
endif()
