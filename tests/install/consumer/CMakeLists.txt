# A downstream project that finds the installed rcac package and builds against it.
cmake_minimum_required(VERSION 3.16)
project(rcac_consumer LANGUAGES CXX)
find_package(rcac 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE rcac::rcac)
