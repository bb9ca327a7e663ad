// Owner of the tests' precompiled header (cpp/tests/CMakeLists.txt): every test reuses it. No tests here.
