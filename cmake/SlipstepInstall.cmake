# `cmake --install` lays out libraries, public headers, the executable and a package
# config, so that another project can `find_package(slipstep)` and link slipstep::planner.
include(CMakePackageConfigHelpers)

set(SLIPSTEP_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/slipstep")

install(TARGETS slipstep_common slipstep_plot slipstep_terrain slipstep_dynamics slipstep_bipedal_slip
                slipstep_multibody slipstep_execution slipstep_planner slipstep_regulation slipstep_io
                slipstep_render
        EXPORT slipstepTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS slipstep RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(module common plot terrain dynamics bipedal_slip multibody execution planner regulation io render)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/${module}/include/"
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
endforeach()

install(EXPORT slipstepTargets NAMESPACE slipstep:: DESTINATION ${SLIPSTEP_INSTALL_CMAKEDIR})
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/slipstepConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/slipstepConfig.cmake"
                              INSTALL_DESTINATION ${SLIPSTEP_INSTALL_CMAKEDIR})
write_basic_package_version_file("${PROJECT_BINARY_DIR}/slipstepConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/slipstepConfig.cmake"
              "${PROJECT_BINARY_DIR}/slipstepConfigVersion.cmake"
        DESTINATION ${SLIPSTEP_INSTALL_CMAKEDIR})
