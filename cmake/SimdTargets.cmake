# Which Google Highway targets the SIMD kernels are compiled for (STEREORIG_SIMD_TARGETS):
#   all     every target Highway can dispatch to: release wheels, whose binary must run well on any CPU;
#   native  only the targets this CPU runs, plus the portable one (EMU128): the sanitizer tree, where each
#           kernel copy costs compile time and a copy this CPU cannot execute is never tested. The tests that
#           run every target still run every compiled one.
set(STEREORIG_SIMD_TARGETS "all" CACHE STRING "Highway targets of the SIMD kernels: all or native")
set_property(CACHE STEREORIG_SIMD_TARGETS PROPERTY STRINGS all native)
if(STEREORIG_SIMD_TARGETS STREQUAL "native")
  find_package(HWY 1.0 CONFIG QUIET NAMES hwy HWY)
  if(NOT TARGET hwy::hwy)
    find_package(hwy 1.0 CONFIG REQUIRED)
  endif()
  try_run(_simd_run _simd_compile "${CMAKE_BINARY_DIR}/simd_probe" "${CMAKE_CURRENT_LIST_DIR}/simd_probe.cpp"
          LINK_LIBRARIES hwy::hwy COMPILE_OUTPUT_VARIABLE _simd_log RUN_OUTPUT_VARIABLE _simd_disabled)
  if(NOT _simd_compile OR NOT _simd_run EQUAL 0 OR NOT _simd_disabled MATCHES "^[0-9]+$")
    message(FATAL_ERROR "STEREORIG_SIMD_TARGETS=native: the Highway probe failed (use 'all'):\n${_simd_log}")
  endif()
  message(STATUS "stereorig: SIMD kernels for this CPU's Highway targets only (HWY_DISABLED_TARGETS=${_simd_disabled})")
  add_compile_definitions(HWY_DISABLED_TARGETS=${_simd_disabled}LL)
elseif(NOT STEREORIG_SIMD_TARGETS STREQUAL "all")
  message(FATAL_ERROR "STEREORIG_SIMD_TARGETS: expected all or native, got '${STEREORIG_SIMD_TARGETS}'")
endif()
