# Depth-layer tests (point clouds, registration, error model, structured light, depth-camera calibration).
stereorig_add_test(test_depth_calibration)
stereorig_add_test(test_structured_light)
stereorig_add_test(test_structured_light_decode)
stereorig_add_test(test_point_cloud)
stereorig_add_test(test_registration)
stereorig_add_test(test_error_model)
