# clearbag_control: SO(3), trajectories, the robot model, the PD controller, the de-noiser, the
# executor, the kinematic robot. Eigen only (through clearbag_core).
add_library(clearbag_control
  robot_cell.cpp
  homing.cpp
  so3.cpp
  trajectory.cpp
  kinematics.cpp
  pd_controller.cpp
  kinematic_robot.cpp
  tool_frames.cpp
  track.cpp
  denoiser.cpp
  executor.cpp
  control_config.cpp
)
add_library(clearbag::control ALIAS clearbag_control)
target_link_libraries(clearbag_control PUBLIC clearbag_core)
clearbag_warnings(clearbag_control)
