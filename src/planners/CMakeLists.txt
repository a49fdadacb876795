# clearbag_planners: every grasp planner by name, for the CLI, the simulated trials and the ROS
# vision node (the learned planner when module learn is built).
add_library(clearbag_planners planner_registry.cpp image_centre_planner.cpp)
add_library(clearbag::planners ALIAS clearbag_planners)
target_link_libraries(clearbag_planners PUBLIC clearbag_io nlohmann_json::nlohmann_json PRIVATE clearbag_vision)
if(TARGET clearbag_learn)
  target_link_libraries(clearbag_planners PRIVATE clearbag_learn)
  target_compile_definitions(clearbag_planners PRIVATE CLEARBAG_PLANNERS_HAVE_LEARN)
endif()
clearbag_warnings(clearbag_planners)
