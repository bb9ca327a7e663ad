# Depth-layer tests (point clouds, registration, error model, structured light, depth-camera calibration).
stereorig_add_test(test_depth_calibration COST 10)
stereorig_add_test(test_structured_light COST 10)
stereorig_add_test(test_structured_light_decode COST 10)
stereorig_add_test(test_point_cloud)
stereorig_add_test(test_registration COST 10)
stereorig_add_test(test_error_model)
# The colour-to-depth SIMD kernels on every Highway target (hwy::SetSupportedTargetsForTest).
stereorig_add_test(test_registration_kernels)
target_include_directories(test_registration_kernels PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src ${PROJECT_SOURCE_DIR}/cpp/tests)
find_package(HWY 1.0 CONFIG QUIET NAMES hwy HWY)
target_link_libraries(test_registration_kernels PRIVATE hwy::hwy)
# test_registration runs ColorToDepth on every Highway target too (the scalar one sends every sample to the
# general path).
target_include_directories(test_registration PRIVATE ${PROJECT_SOURCE_DIR}/cpp/tests)
target_link_libraries(test_registration PRIVATE hwy::hwy)
# The decoder's contrast normalization (an internal function, so the internal headers too).
stereorig_add_test(test_local_contrast)
target_include_directories(test_local_contrast PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
