<!-- The RealSense colour + depth set-up clearbag expects (docs/calibration.md, "Camera"):
     realsense2_camera's rs_camera.launch with colour at 1280x720 and depth aligned to colour, so
     that /camera/aligned_depth_to_color/image_raw shares the colour's pixel grid and
     camera_color_optical_frame. Without these arguments the driver starts at the device's default
     profile (often 640x480) with unaligned depth only.
     Args: color_width, color_height, fps (colour and depth), align_depth, serial_no (one of several
     cameras; "" = any). Needs the realsense2_camera package on the robot PC. -->
<launch>
  <arg name="color_width" default="1280"/>
  <arg name="color_height" default="720"/>
  <arg name="fps" default="30"/>
  <arg name="align_depth" default="true"/>
  <arg name="serial_no" default=""/>

  <include file="$(find realsense2_camera)/launch/rs_camera.launch">
    <arg name="camera" value="camera"/>
    <arg name="serial_no" value="$(arg serial_no)"/>
    <arg name="color_width" value="$(arg color_width)"/>
    <arg name="color_height" value="$(arg color_height)"/>
    <arg name="color_fps" value="$(arg fps)"/>
    <arg name="depth_fps" value="$(arg fps)"/>
    <arg name="align_depth" value="$(arg align_depth)"/>
    <arg name="enable_sync" value="true"/>
  </include>
</launch>
