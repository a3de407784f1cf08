# A program built against an installed splatrig:
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=/where/splatrig/is/installed
#   cmake --build build-example && build-example/rig_pose_render avatar.ply posed.png
cmake_minimum_required(VERSION 3.25)
project(splatrig_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(splatrig 0.1 REQUIRED)
add_executable(rig_pose_render rig_pose_render.cpp)
target_link_libraries(rig_pose_render PRIVATE splatrig::splatrig)
