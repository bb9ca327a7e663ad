# Device-layer tests: the shared core here; each backend appends its own tests below.
stereorig_add_test(test_device_core)
# The core tests include internal headers (devices/...).
target_include_directories(test_device_core PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
