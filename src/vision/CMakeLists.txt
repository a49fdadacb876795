# clearbag_vision: the classical planners (exact, fast, depth-aware) and overlays. OpenCV.
add_library(clearbag_vision
  placeholder.cpp
)
add_library(clearbag::vision ALIAS clearbag_vision)
target_link_libraries(clearbag_vision PUBLIC clearbag_io)
clearbag_warnings(clearbag_vision)
