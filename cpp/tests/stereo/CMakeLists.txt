# GoogleTest units of the stereo layer (stereorig_add_test from cpp/tests/CMakeLists.txt).
