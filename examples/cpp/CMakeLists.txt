# A robot app embedding stereorig: configure with -Dstereorig_DIR=$(python -c "import stereorig; print(stereorig.get_cmake_dir())")
# or, after `cmake --install`, with CMAKE_PREFIX_PATH pointing at the install prefix.
cmake_minimum_required(VERSION 3.18)
project(stereorig_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(stereorig 0.1 CONFIG REQUIRED)

add_executable(project_points project_points.cpp)
target_link_libraries(project_points PRIVATE stereorig::stereorig)
