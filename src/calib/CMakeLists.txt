# clearbag_calib: camera-to-robot calibration: the camera pose file, the eye-to-hand solver
# (OpenCV calib3d), and, with OpenCV's aruco module (Debian: libopencv-contrib-dev), the ChArUco
# board; with the sim module, the simulated calibration scene.
find_package(OpenCV QUIET COMPONENTS calib3d)
if(NOT OpenCV_FOUND)
  message(WARNING "OpenCV calib3d not found: the calib module (clearbag calibrate) is not built")
  return()
endif()
add_library(clearbag_calib
  camera_pose_file.cpp
  hand_eye.cpp
  tool_moves.cpp
  calibration_poses.cpp
)
add_library(clearbag::calib ALIAS clearbag_calib)
target_include_directories(clearbag_calib SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(clearbag_calib PUBLIC clearbag_control opencv_core opencv_calib3d nlohmann_json::nlohmann_json)
clearbag_warnings(clearbag_calib)

find_package(OpenCV QUIET COMPONENTS aruco)
if(NOT OpenCV_FOUND OR NOT TARGET opencv_aruco)
  message(STATUS "OpenCV aruco (libopencv-contrib-dev) not found: clearbag calibrate hand-eye is not built")
  return()
endif()
target_sources(clearbag_calib PRIVATE charuco.cpp)
target_link_libraries(clearbag_calib PUBLIC opencv_aruco opencv_imgproc)
target_compile_definitions(clearbag_calib PUBLIC CLEARBAG_HAVE_ARUCO)

if(TARGET clearbag_sim)
  add_library(clearbag_calib_sim sim_hand_eye.cpp)
  target_link_libraries(clearbag_calib_sim PUBLIC clearbag_calib clearbag_sim opencv_imgcodecs)
  clearbag_warnings(clearbag_calib_sim)
endif()
