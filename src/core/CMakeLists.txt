# clearbag_core: frames, units, grasp types, camera models, errors, the robot interface and the
# one robot description (links, limits, tool offset) that the controller and the simulator read.
# Eigen only.
add_library(clearbag_core
  camera_model.cpp
  durable_file.cpp
  progress.cpp
  robot_description.cpp
)
add_library(clearbag::core ALIAS clearbag_core)
target_include_directories(clearbag_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(clearbag_core PUBLIC Eigen3::Eigen)
clearbag_warnings(clearbag_core)
