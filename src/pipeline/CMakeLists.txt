# clearbag_pipeline: the grasp pipeline (perceive, choose a reachable grasp, execute, outcome),
# written once against Camera, GraspPlanner and Robot, so the in-process simulation, the kinematic
# robot and the ROS control node run the same object. No MuJoCo, no ROS.
add_library(clearbag_pipeline
  grasp_pipeline.cpp
)
add_library(clearbag::pipeline ALIAS clearbag_pipeline)
target_link_libraries(clearbag_pipeline PUBLIC clearbag_core clearbag_io clearbag_control)
clearbag_warnings(clearbag_pipeline)
