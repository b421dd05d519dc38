# Builds against an installed longstream-vk only (find_package), never the source tree:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/path/to/prefix && cmake --build build-examples
cmake_minimum_required(VERSION 3.25)
project(longstream_vk_examples LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(longstream_vk 0.1 REQUIRED)

add_executable(poses_from_images poses_from_images.cpp ppm_image.cpp)
target_link_libraries(poses_from_images PRIVATE longstream_vk::longstream_vk)
