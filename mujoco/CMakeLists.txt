# slipstep::mujoco — MuJoCo as an independent plant (issue 16): the MJCF of a slipstep.model/1
# robot on a terrain (mjcf.hpp), and MuJoCo itself stays in this module's sources.
slipstep_add_module(mujoco
  src/mjcf.cpp
  src/engine.cpp
)
target_link_libraries(slipstep_mujoco PUBLIC slipstep_multibody slipstep_terrain PRIVATE mujoco::mujoco)
