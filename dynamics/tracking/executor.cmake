# The plan executor (issue 8): runs a plan's jumps on the 3-link point-foot hopper through the
# hybrid simulator, phase by phase, with the closed-form step-to-step corrections; and on the
# 4-link flat-foot hopper with a Guo gait per step (guo_executor.cpp).
target_sources(slipstep_tracking PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/executor.cpp
                                         ${CMAKE_CURRENT_SOURCE_DIR}/src/guo_executor.cpp)
