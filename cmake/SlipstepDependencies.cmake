# Every third-party dependency of slipstep, all from Debian 12 packages
# (scripts/setup-debian.sh installs them). Found once here so that later modules
# need no CMake surgery; each module links only what it owns (see DESIGN.md).

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS graph)          # Graph (+ header-only Odeint, Math)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(NLopt REQUIRED)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)                                  # io: grey height images (heightmaps)
# MuJoCo 2.2.2 (libmujoco-dev): the independent plant of mujoco/, imported target mujoco::mujoco.
find_package(mujoco 2.2 REQUIRED)

# CGAL 5.5 is header-only; silence its build-type warning, we set our own flags.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
set(CGAL_DATA_DIR "${CMAKE_CURRENT_BINARY_DIR}" CACHE PATH "unused CGAL data dir")
find_package(CGAL 5.5 REQUIRED)

# OMPL 1.5 ships a variable-style config (no imported target): wrap it in one.
# Its libraries need boost_filesystem/serialization/system (see setup-debian.sh).
find_package(ompl 1.5 REQUIRED)
if(NOT TARGET slipstep_ompl)
  add_library(slipstep_ompl INTERFACE IMPORTED GLOBAL)
  target_include_directories(slipstep_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(slipstep_ompl INTERFACE ${OMPL_LIBRARIES})
endif()

if(SLIPSTEP_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED)
endif()
if(SLIPSTEP_BUILD_BENCH)
  find_package(benchmark 1.7 REQUIRED)
endif()
