# A C++ program using an installed legmotion: find_package(legmotion), target legmotion::legmotion.
cmake_minimum_required(VERSION 3.18)
project(legmotion_example_walk LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(legmotion REQUIRED)
add_executable(walk walk.cpp)
target_link_libraries(walk PRIVATE legmotion::legmotion)
