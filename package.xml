<?xml version="1.0"?>
<!-- Lets ROS tooling (rospack, roslaunch's $(find clearbag) and pkg="clearbag") find this plain
     CMake project: export ROS_PACKAGE_PATH=<repository root>. See docs/ros.md. -->
<package format="2">
  <name>clearbag</name>
  <version>0.1.0</version>
  <description>Vision and control for grasping clear plastic bags: ROS 1 nodes for a Sawyer with a RealSense.</description>
  <maintainer email="clearbag@example.org">clearbag</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>message_filters</depend>
  <depend>rosbag</depend>
  <export>
    <build_type>cmake</build_type>
  </export>
</package>
