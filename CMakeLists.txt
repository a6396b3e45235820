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
option(SLIPSTEP_PYTHON "Build the Python package (pybind11; see python/)" ON)
# The Python module links the static libraries into a shared object: they are compiled as
# position-independent code (no measurable cost on x86-64; bench/ figures unchanged).
if(SLIPSTEP_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

# Unity builds, on unless the cache says otherwise: each target's sources compile in batches of
# eight, so nlohmann-json, Eigen, CGAL, OMPL and GoogleTest are parsed, and their templates
# instantiated and compiled, once per batch instead of once per file (the app library's 12
# sources: 128 s of CPU one by one, 44 s in two batches; `.ci/run` prints each phase's time).
# Sources therefore keep their file-local names distinct within a target. Turn it off
# (-DCMAKE_UNITY_BUILD=OFF) for the fastest rebuild after editing one file.
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(SlipstepDependencies)   # find_package for every dependency, once, here
include(SlipstepWarnings)       # slipstep_set_warnings(target)
include(SlipstepModule)         # slipstep_add_module(name sources...)
include(GNUInstallDirs)

# The layers, lowest first; each module uses only those above it in this list (README,
# "Architecture").
add_subdirectory(common)        # slipstep::common   field errors, strict field names, Point
add_subdirectory(plot)          # slipstep::plot     SVG canvas
add_subdirectory(terrain)       # slipstep::terrain  terrain, generators, segmentation (CGAL), clearance
add_subdirectory(dynamics)      # slipstep::dynamics the active SLIP: closed form, apex maps, oracle
add_subdirectory(bipedal_slip)  # slipstep::bipedal_slip  the walking SLIP template
add_subdirectory(multibody)     # slipstep::multibody planar rigid-body dynamics, hybrid simulator
add_subdirectory(execution)     # slipstep::execution controllers, executors, robots
add_subdirectory(mujoco)        # slipstep::mujoco    MuJoCo as the independent plant (MJCF, engine)
add_subdirectory(planner)       # slipstep::planner  Algorithm 1, Boost.Graph, OMPL
add_subdirectory(regulation)    # slipstep::regulation speed and apex-height regulation
add_subdirectory(io)            # slipstep::io       every JSON document (nlohmann-json only here)
add_subdirectory(render)        # slipstep::render   SVG drawings of terrains, plans, executions, ...
add_subdirectory(app)           # the `slipstep` executable: jobs, CLI, JSON-RPC service
if(SLIPSTEP_PYTHON)
  add_subdirectory(python)      # the Python package `slipstep` (pybind11)
endif()

if(SLIPSTEP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SLIPSTEP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(SlipstepInstall)
