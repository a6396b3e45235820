# The 5-DOF biped walking controllers (issue 9 items 4-8): Garofalo-Ott feedback linearisation
# and multi-priority control over the bipedal SLIP template (slipstep::slip).
target_sources(slipstep_tracking PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/biped_model.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/biped_control.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/biped_walk.cpp
)
