# clearbag_sim: the MuJoCo world (arm from the one robot description, gripper, table, ball, bag),
# the capture model, the offscreen RGB-D renderer with the film shading and sensor model. It takes
# joint velocity and gripper commands and never depends on the controller (clearbag_control).
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h PATHS /usr/include /usr/local/include)
find_library(MUJOCO_LIBRARY mujoco)
find_library(EGL_LIBRARY EGL)
find_library(GL_LIBRARY GL)
if(NOT MUJOCO_INCLUDE_DIR OR NOT MUJOCO_LIBRARY)
  message(WARNING "MuJoCo (libmujoco-dev) not found: the sim module is not built")
  return()
endif()
add_library(clearbag_sim
  mujoco_errors.cpp
  sim_config.cpp
  camera_setup.cpp
  mjcf_builder.cpp
  model_cache.cpp
  world.cpp
  capture_model.cpp
  bag_setup.cpp
  ground_truth.cpp
  sim_state.cpp
  step_profile.cpp
  grasp_outcome.cpp
  mujoco_robot.cpp
  egl_context.cpp
  renderer.cpp
  sensor_noise.cpp
  sim_camera.cpp
  film_look.cpp
  realism.cpp
  texture_stats.cpp
  contacts.cpp
)
add_library(clearbag::sim ALIAS clearbag_sim)
target_include_directories(clearbag_sim SYSTEM PUBLIC ${MUJOCO_INCLUDE_DIR})
target_link_libraries(clearbag_sim PUBLIC clearbag_core clearbag_io ${MUJOCO_LIBRARY})
if(EGL_LIBRARY AND GL_LIBRARY)
  target_link_libraries(clearbag_sim PUBLIC ${EGL_LIBRARY} ${GL_LIBRARY})
endif()
clearbag_warnings(clearbag_sim)
