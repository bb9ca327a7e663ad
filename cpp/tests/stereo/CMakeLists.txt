# GoogleTest units of the stereo layer (stereorig_add_test from cpp/tests/CMakeLists.txt).
stereorig_add_test(test_sgm)
target_compile_definitions(test_sgm PRIVATE STEREORIG_STEREO_DATA="${PROJECT_SOURCE_DIR}/../shared/data/stereo")
stereorig_add_test(test_reproject)
stereorig_add_test(test_rectify)
stereorig_add_test(test_epipolar)
stereorig_add_test(test_triangulate)
