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
    message_filters rosbag visualization_msgs)
set(CLEARBAG_ROS_FOUND TRUE)
foreach(pkg IN LISTS CLEARBAG_ROS_PACKAGES)
  find_package(${pkg} CONFIG QUIET)
  if(NOT ${pkg}_FOUND)
    set(CLEARBAG_ROS_FOUND FALSE)
    list(APPEND CLEARBAG_ROS_MISSING ${pkg})
    break()  # the later packages need the earlier ones (roscpp first)
  endif()
endforeach()
# gencpp (and genpy for the Python message classes) from the installed ROS: Debian's layout
# (/usr/lib/gencpp, /usr/share/gencpp), a Noetic install (/opt/ros/noetic/lib/gencpp, its share/),
# or catkin's next to roscpp's CMake config. Override with -DCLEARBAG_GENCPP=... etc.
get_filename_component(roscpp_prefix "${roscpp_DIR}/../../.." ABSOLUTE)
set(gen_prefixes /usr /opt/ros/noetic ${roscpp_prefix})
find_file(CLEARBAG_GENCPP gen_cpp.py PATHS ${gen_prefixes} PATH_SUFFIXES lib/gencpp NO_DEFAULT_PATH
          DOC "gencpp's generator script")
find_path(CLEARBAG_GENCPP_TEMPLATES msg.h.template PATHS ${gen_prefixes} PATH_SUFFIXES share/gencpp
          NO_DEFAULT_PATH DOC "gencpp's templates")
find_file(CLEARBAG_GENPY genmsg_py.py PATHS ${gen_prefixes} PATH_SUFFIXES lib/genpy NO_DEFAULT_PATH
          DOC "genpy's message generator (optional: Python classes for rostopic)")
if(CLEARBAG_ROS_FOUND AND (NOT CLEARBAG_GENCPP OR NOT CLEARBAG_GENCPP_TEMPLATES OR NOT EXISTS ${Python3_EXECUTABLE}))
  set(CLEARBAG_ROS_FOUND FALSE)
  list(APPEND CLEARBAG_ROS_MISSING "gencpp (looked in ${gen_prefixes}: set CLEARBAG_GENCPP to gen_cpp.py and "
                                   "CLEARBAG_GENCPP_TEMPLATES to its template folder; Debian: python3-gencpp)")
endif()
if(NOT CLEARBAG_ROS_FOUND)
  if(CLEARBAG_WITH_ROS)
    message(WARNING "clearbag_ros skipped: ROS 1 not found (${CLEARBAG_ROS_MISSING}). Debian: run "
                    "scripts/setup.sh; Ubuntu 20.04 + Noetic: source /opt/ros/noetic/setup.bash before cmake "
                    "(docs/robot.md, \"Build\")")
  endif()
  return()
endif()
message(STATUS "clearbag_ros: gencpp ${CLEARBAG_GENCPP}, genpy ${CLEARBAG_GENPY}")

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
# Python classes (rostopic echo): build/ros_msgs/python/<pkg>/msg, with the package folder under
# build/ros_msgs/share/<pkg> (package.xml + msg/) for ROS_PACKAGE_PATH; scripts/ros_env.sh sets both.
set(CLEARBAG_MSG_PYTHON ${CMAKE_BINARY_DIR}/ros_msgs/python)
set(generated_python)
if(CLEARBAG_GENPY)
  foreach(pkg intera_core_msgs clearbag_msgs)
    file(GLOB msgs CONFIGURE_DEPENDS ${msg_root}/${pkg}/*.msg)
    set(pkg_py ${CLEARBAG_MSG_PYTHON}/${pkg})
    set(py_outputs)
    foreach(msg IN LISTS msgs)
      get_filename_component(name ${msg} NAME_WE)
      list(APPEND py_outputs ${pkg_py}/msg/_${name}.py)
      add_custom_command(
        OUTPUT ${pkg_py}/msg/_${name}.py
        COMMAND ${Python3_EXECUTABLE} ${CLEARBAG_GENPY} ${msg} -p ${pkg} -o ${pkg_py}/msg ${msg_search}
        DEPENDS ${msg} ${msgs}
        COMMENT "genpy ${pkg}/${name}"
        VERBATIM)
    endforeach()
    add_custom_command(
      OUTPUT ${pkg_py}/msg/__init__.py ${pkg_py}/__init__.py
      COMMAND ${Python3_EXECUTABLE} ${CLEARBAG_GENPY} --initpy -p ${pkg} -o ${pkg_py}/msg
      COMMAND ${CMAKE_COMMAND} -E touch ${pkg_py}/__init__.py
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/ros_msgs/share/${pkg}
      COMMAND ${CMAKE_COMMAND} -E copy_directory ${msg_root}/${pkg} ${CMAKE_BINARY_DIR}/ros_msgs/share/${pkg}/msg
      COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_BINARY_DIR}/ros_msgs/share/${pkg}/package.xml -DPKG=${pkg}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/write_package_xml.cmake
      DEPENDS ${py_outputs}
      COMMENT "genpy ${pkg} (package)"
      VERBATIM)
    list(APPEND generated_python ${py_outputs} ${pkg_py}/msg/__init__.py)
  endforeach()
endif()
add_custom_target(clearbag_ros_msgs ALL DEPENDS ${generated_headers} ${generated_python})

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
  safety_latch.cpp
  realtime.cpp
  markers.cpp
  calibration_views.cpp
  view_recorder.cpp
  hover_behaviour.cpp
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
                                          opencv_imgproc opencv_imgcodecs spdlog::spdlog Threads::Threads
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
  target_link_libraries(clearbag_${node}_node PRIVATE clearbag_ros nlohmann_json::nlohmann_json)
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

# The command thread's gaps under CPU load, with and without real-time priority (docs/robot.md).
add_executable(command_gaps ${PROJECT_SOURCE_DIR}/bench/command_gaps.cpp)
target_link_libraries(command_gaps PRIVATE clearbag_ros)
set_target_properties(command_gaps PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
