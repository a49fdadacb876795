# clearbag_ros: ROS 1 nodes and messages (optional: CLEARBAG_WITH_ROS).
#
# Built with plain CMake against Debian bookworm's ROS 1 packages (see docs/ros.md and
# ../shared/reference/ros1_notes.md): find_package(<pkg> CONFIG) per ROS package, messages generated
# with gencpp without catkin. When the ROS packages are missing the module is skipped with a
# message, so that a build with -DCLEARBAG_WITH_ROS=ON still works on a machine without ROS.

# Message generation runs gencpp, which needs the system interpreter (genmsg lives there, not in
# a pyenv interpreter that may come first on PATH).
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for ROS message generation")
set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for ROS message generation")

set(CLEARBAG_ROS_PACKAGES roscpp std_msgs sensor_msgs geometry_msgs std_srvs cv_bridge
    message_filters rosbag)
set(CLEARBAG_ROS_FOUND TRUE)
foreach(pkg IN LISTS CLEARBAG_ROS_PACKAGES)
  find_package(${pkg} CONFIG QUIET)
  if(NOT ${pkg}_FOUND)
    set(CLEARBAG_ROS_FOUND FALSE)
    list(APPEND CLEARBAG_ROS_MISSING ${pkg})
    break()  # the later packages need the earlier ones (roscpp first)
  endif()
endforeach()
set(CLEARBAG_GENCPP /usr/lib/gencpp/gen_cpp.py CACHE FILEPATH "gencpp's generator script")
set(CLEARBAG_GENCPP_TEMPLATES /usr/share/gencpp CACHE PATH "gencpp's templates")
if(NOT EXISTS ${CLEARBAG_GENCPP} OR NOT EXISTS ${Python3_EXECUTABLE})
  set(CLEARBAG_ROS_FOUND FALSE)
  list(APPEND CLEARBAG_ROS_MISSING python3-gencpp)
endif()
if(NOT CLEARBAG_ROS_FOUND)
  message(WARNING "clearbag_ros skipped: ROS 1 packages not found (${CLEARBAG_ROS_MISSING}); "
                  "run scripts/setup.sh to install them")
  return()
endif()

# --- messages (gencpp without catkin) -------------------------------------------------------
set(CLEARBAG_MSG_INCLUDE ${CMAKE_BINARY_DIR}/ros_msgs/include)
set(msg_root ${CMAKE_CURRENT_SOURCE_DIR}/msg)
set(msg_search
  -I std_msgs:${std_msgs_DIR}/../msg
  -I geometry_msgs:${geometry_msgs_DIR}/../msg
  -I sensor_msgs:${sensor_msgs_DIR}/../msg
  -I intera_core_msgs:${msg_root}/intera_core_msgs
  -I clearbag_msgs:${msg_root}/clearbag_msgs)
set(generated_headers)
foreach(pkg intera_core_msgs clearbag_msgs)
  file(GLOB msgs CONFIGURE_DEPENDS ${msg_root}/${pkg}/*.msg)
  foreach(msg IN LISTS msgs)
    get_filename_component(name ${msg} NAME_WE)
    set(out ${CLEARBAG_MSG_INCLUDE}/${pkg}/${name}.h)
    add_custom_command(
      OUTPUT ${out}
      COMMAND ${Python3_EXECUTABLE} ${CLEARBAG_GENCPP} ${msg} -p ${pkg}
              -o ${CLEARBAG_MSG_INCLUDE}/${pkg} -e ${CLEARBAG_GENCPP_TEMPLATES} ${msg_search}
      DEPENDS ${msg} ${msgs} ${CLEARBAG_GENCPP}
      COMMENT "gencpp ${pkg}/${name}"
      VERBATIM)
    list(APPEND generated_headers ${out})
  endforeach()
endforeach()
add_custom_target(clearbag_ros_msgs DEPENDS ${generated_headers})

# --- library: adapters, conversions, the safety guard, the node logic ----------------------
add_library(clearbag_ros
  conversions.cpp
  command_guard.cpp
  ros_config.cpp
  ros_camera.cpp
  ros_robot.cpp
  debug_overlay.cpp
  control_behaviour.cpp
  bag_camera.cpp
  synthetic_camera.cpp
  intera_gripper.cpp
)
add_library(clearbag::ros ALIAS clearbag_ros)
add_dependencies(clearbag_ros clearbag_ros_msgs)
set(ros_include_dirs)
set(ros_libraries)
foreach(pkg IN LISTS CLEARBAG_ROS_PACKAGES)
  list(APPEND ros_include_dirs ${${pkg}_INCLUDE_DIRS})
  list(APPEND ros_libraries ${${pkg}_LIBRARIES})
endforeach()
target_include_directories(clearbag_ros SYSTEM PUBLIC ${CLEARBAG_MSG_INCLUDE} ${ros_include_dirs})
target_link_libraries(clearbag_ros PUBLIC clearbag_vision clearbag_control clearbag_pipeline clearbag_planners ${ros_libraries}
                                          opencv_imgproc spdlog::spdlog Threads::Threads
                                     PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(clearbag_ros PUBLIC CLEARBAG_HAVE_ROS)
# The camera pose file (camera_model/pose_source: file) and, when tf2_ros is installed
# (libtf2-ros-dev), the TF lookup base -> camera optical frame (pose_source: tf).
target_link_libraries(clearbag_ros PUBLIC clearbag_calib)
# Found by hand: Debian's tf2_rosConfig.cmake pulls in actionlib and genmsg, which need catkin.
find_path(CLEARBAG_TF2_ROS_INCLUDE tf2_ros/transform_listener.h)
find_library(CLEARBAG_TF2_ROS_LIBRARY tf2_ros)
find_library(CLEARBAG_TF2_LIBRARY tf2)
if(CLEARBAG_TF2_ROS_INCLUDE AND CLEARBAG_TF2_ROS_LIBRARY AND CLEARBAG_TF2_LIBRARY)
  target_include_directories(clearbag_ros SYSTEM PUBLIC ${CLEARBAG_TF2_ROS_INCLUDE})
  target_link_libraries(clearbag_ros PUBLIC ${CLEARBAG_TF2_ROS_LIBRARY} ${CLEARBAG_TF2_LIBRARY})
  target_compile_definitions(clearbag_ros PUBLIC CLEARBAG_HAVE_TF2)
else()
  message(STATUS "tf2_ros (libtf2-ros-dev) not found: camera_model/pose_source tf is not available")
endif()
clearbag_warnings(clearbag_ros)

# --- nodes ----------------------------------------------------------------------------------
foreach(node vision control sim)
  add_executable(clearbag_${node}_node nodes/${node}_node.cpp)
  target_link_libraries(clearbag_${node}_node PRIVATE clearbag_ros)
  set_target_properties(clearbag_${node}_node PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  clearbag_warnings(clearbag_${node}_node)
endforeach()

# world: mujoco in the sim node (the MuJoCo world of module sim, on simulated time).
if(TARGET clearbag_sim AND TARGET clearbag_trials_sim)
  target_sources(clearbag_sim_node PRIVATE nodes/mujoco_sim.cpp)
  # the sim trial's camera (trials::make_full_fidelity_camera): the same frames as `clearbag sim trial`
  target_link_libraries(clearbag_sim_node PRIVATE clearbag_sim clearbag_trials_sim)
  target_compile_definitions(clearbag_sim_node PRIVATE CLEARBAG_ROS_HAVE_SIM)
endif()
