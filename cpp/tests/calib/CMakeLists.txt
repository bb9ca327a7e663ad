# GoogleTest units of the calib layer (stereorig_add_test from cpp/tests/CMakeLists.txt).
