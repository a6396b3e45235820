# The Python package `slipstep` (python/slipstep/ over the C++ module _slipstep, pybind11):
# built into ${CMAKE_BINARY_DIR}/python/slipstep, so that PYTHONPATH=build/python imports it
# from the build tree, and installed by `cmake --install` under the prefix at
# SLIPSTEP_PYTHON_INSTALL_DIR (default lib/python3.X/dist-packages: with the default prefix
# /usr/local that is on Debian's python3 path; under another prefix, put PREFIX/lib/python3.X/
# dist-packages on PYTHONPATH).
# The Python is Debian's /usr/bin/python3 by default (numpy, pybind11 and Dask are Debian
# packages for that interpreter); -DPython3_EXECUTABLE=... picks another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
set(SLIPSTEP_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "the python3 of the package and its tests")
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(package_dir ${CMAKE_BINARY_DIR}/python/slipstep)
pybind11_add_module(_slipstep MODULE src/module.cpp src/methods.cpp)
target_link_libraries(_slipstep PRIVATE slipstep_app)
target_compile_definitions(_slipstep PRIVATE SLIPSTEP_VERSION="${PROJECT_VERSION}")
set_target_properties(_slipstep PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
slipstep_set_warnings(_slipstep)

file(GLOB package_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/slipstep/*.py)
foreach(source ${package_sources})
  get_filename_component(name ${source} NAME)
  configure_file(${source} ${package_dir}/${name} COPYONLY)
endforeach()

set(SLIPSTEP_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "where `cmake --install` puts the slipstep package (relative: under the prefix)")
install(TARGETS _slipstep LIBRARY DESTINATION ${SLIPSTEP_PYTHON_INSTALL_DIR}/slipstep)
install(FILES ${package_sources} DESTINATION ${SLIPSTEP_PYTHON_INSTALL_DIR}/slipstep)

