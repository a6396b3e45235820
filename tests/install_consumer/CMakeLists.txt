# A stand-alone project that uses an installed slipstep the way another team would.
cmake_minimum_required(VERSION 3.22)
project(slipstep_consumer LANGUAGES CXX)
find_package(slipstep 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE slipstep::planner)
