# clearbag_io: RGB-D frames, the camera and grasp-planner interfaces, npy and image files, the
# paper's data set format. Kept apart from core so that control links Eigen alone.
add_library(clearbag_io
  rgbd_frame.cpp
  image_io.cpp
  npy.cpp
  paper_dataset.cpp
  grasp_planner.cpp
)
add_library(clearbag::io ALIAS clearbag_io)
target_link_libraries(clearbag_io PUBLIC clearbag_core opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(clearbag_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
clearbag_warnings(clearbag_io)
