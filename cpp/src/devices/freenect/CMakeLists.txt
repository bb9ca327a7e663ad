# libfreenect backend (Kinect v1). Compiled only when pkg-config finds libfreenect; linked PRIVATE so no
# libfreenect header or symbol leaks into stereorig's public interface. Functions that fakenect (the replay
# library of the same soname) does not export are looked up at run time (freenect_library.cpp), so the same
# libstereorig runs against either.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(FREENECT IMPORTED_TARGET GLOBAL libfreenect)
endif()
if(FREENECT_FOUND)
  message(STATUS "stereorig: libfreenect ${FREENECT_VERSION} found, building the freenect:// backend")
  target_sources(stereorig PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/freenect_library.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/fakenect_dump.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/depth_conversion.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/buffer_pool.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/freenect_modes.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/freenect_device.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/freenect_backend.cpp
  )
  target_compile_definitions(stereorig PRIVATE STEREORIG_HAVE_FREENECT
                             STEREORIG_FREENECT_VERSION="${FREENECT_VERSION}")
  target_link_libraries(stereorig PRIVATE PkgConfig::FREENECT ${CMAKE_DL_LIBS})
  # cpp/tests/devices adds the fakenect tests only when this backend is built.
  set_property(GLOBAL PROPERTY STEREORIG_FREENECT_BACKEND ON)
  # fakenect (Debian's libfreenect-dev ships it next to the library) replays dump folders: the tests use it.
  if(EXISTS "${FREENECT_LIBDIR}/fakenect")
    set_property(GLOBAL PROPERTY STEREORIG_FAKENECT_DIR "${FREENECT_LIBDIR}/fakenect")
  endif()
else()
  message(STATUS "stereorig: libfreenect not found (apt install libfreenect-dev), no freenect:// backend")
endif()
