cmake_minimum_required(VERSION 3.22)
project(slipstep VERSION 0.1.0
        DESCRIPTION "Footstep and foothold planning for hopping and running robots (active SLIP)"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SLIPSTEP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SLIPSTEP_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SLIPSTEP_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SLIPSTEP_FUZZ "Build the libFuzzer targets (needs clang; see scripts/fuzz.sh)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(SlipstepDependencies)   # find_package for every dependency, once, here
include(SlipstepWarnings)       # slipstep_set_warnings(target)
include(SlipstepModule)         # slipstep_add_module(name sources...)
include(GNUInstallDirs)

add_subdirectory(common)
add_subdirectory(dynamics)
add_subdirectory(terrain)
add_subdirectory(planner)
add_subdirectory(server)

if(SLIPSTEP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SLIPSTEP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(SlipstepInstall)
