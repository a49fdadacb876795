# clearbag_vision: the classical planners (exact, fast, depth-aware), overlays, synthetic frames.
add_library(clearbag_vision
  classical_config.cpp
  classical_planner.cpp
  contour_geometry.cpp
  overlay.cpp
  paper_camera.cpp
  synthetic.cpp
  border_planner.cpp
)
add_library(clearbag::vision ALIAS clearbag_vision)
target_link_libraries(clearbag_vision PUBLIC clearbag_io nlohmann_json::nlohmann_json)
clearbag_warnings(clearbag_vision)
