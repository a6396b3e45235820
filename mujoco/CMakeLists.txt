# slipstep::mujoco — MuJoCo as an independent plant (issue 16): the MJCF of a slipstep.model/1
# robot on a terrain (mjcf.hpp), MuJoCo compiled from it (engine.hpp) and MuJoCo as an
# execution::Plant (plant.hpp). MuJoCo's headers stay in this module's sources.
slipstep_add_module(mujoco
  src/mjcf.cpp
  src/engine.cpp
  src/plant.cpp
)
target_link_libraries(slipstep_mujoco PUBLIC slipstep_multibody slipstep_terrain slipstep_execution PRIVATE mujoco::mujoco)
