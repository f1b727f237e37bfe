# A separate project that uses the installed package: find_package(vine), link vine::vine.
cmake_minimum_required(VERSION 3.22)
project(vine_install_consumer LANGUAGES CXX)
find_package(vine 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vine::vine)
