# GoogleTest units of the stereo layer (stereorig_add_test from cpp/tests/CMakeLists.txt).
stereorig_add_test(test_sgm)
target_compile_definitions(test_sgm PRIVATE STEREORIG_STEREO_DATA="${PROJECT_SOURCE_DIR}/tests/data/middlebury")
stereorig_add_test(test_reproject)
stereorig_add_test(test_rectify)
stereorig_add_test(test_epipolar)
stereorig_add_test(test_triangulate)
# The shared post-processing (an internal header, so cpp/src on the include path).
stereorig_add_test(test_speckle_filter)
target_include_directories(test_speckle_filter PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
