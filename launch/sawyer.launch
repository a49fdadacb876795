<!-- clearbag on a real Sawyer with a RealSense (docs/ros.md, "On a real Sawyer").
     The robot runs the ROS master: export ROS_MASTER_URI=http://<sawyer>:11311 and ROS_IP=<this PC>
     first, and ROS_PACKAGE_PATH=<clearbag repository> so that pkg="clearbag" resolves.
     camera:=true starts the RealSense through launch/realsense.launch (1280x720, depth aligned to
     colour); camera:=false expects a driver started separately on the same topics. Enable the
     robot first (intera enable). The camera pose: camera_pose:=FILE (written by clearbag calibrate
     hand-eye), else config/ros.yaml's camera_model (docs/calibration.md).
     Nothing moves until:  rostopic pub -1 /clearbag/start std_msgs/Empty
     Safe stop:            rostopic pub -1 /clearbag/stop std_msgs/Empty   (or Ctrl-C; keep a hand on the E-stop)
     Args: planner (classical | classical-exact | classical-depth | border | learned), model (learned: its file), record (true: rosbag of the run), bag (its path), gripper (intera: Sawyer's
     electric gripper through /io/end_effector/right_gripper/*; clearbag: clearbag_msgs topics),
     cell (clearbag | paper), velocity_scale (0.3 bring-up, 1.0 the paper's speeds), dry_run (true: the
     commands go to /clearbag/dry_run/*, the arm does not move), rviz. Bring-up: docs/robot.md. -->
<launch>
  <arg name="planner" default="classical"/>
  <arg name="model" default=""/>  <!-- planner learned: its model file ("" = the default model) -->
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env HOME)/clearbag_run.bag"/>
  <arg name="params" default="$(find clearbag)/config/ros.yaml"/>
  <arg name="gripper" default="intera"/>
  <arg name="camera" default="true"/>
  <arg name="camera_pose" default=""/>  <!-- camera pose JSON: the vision node maps pixels with camera_info + this pose -->
  <arg name="cell" default="clearbag"/>          <!-- robot cell preset: clearbag | paper (docs/frames.md "The robot cell") -->
  <arg name="velocity_scale" default="0.3"/>     <!-- 0.3 bring-up; 1.0 the paper's speeds -->
  <arg name="dry_run" default="false"/>          <!-- true: commands go to /clearbag/dry_run/*, the arm does not move -->
  <arg name="rviz" default="false"/>             <!-- true: rviz with config/clearbag.rviz -->
  <arg name="behaviour" default="grasp"/>        <!-- grasp | home | calibration_views | hover (docs/calibration.md) -->
  <arg name="calibration_poses" default=""/>     <!-- calibration_views: the pose list JSON -->
  <arg name="calibration_views" default="$(env HOME)/clearbag_calibration_views"/>  <!-- calibration_views: where views.json and the images go -->
  <arg name="hover_point" default="[0.545, 0.086, -0.028]"/>  <!-- hover: the table point [m] (clearbag calibrate hover prints it) -->

  <rosparam command="load" file="$(arg params)"/>
  <include file="$(find clearbag)/launch/realsense.launch" if="$(arg camera)"/>

  <node pkg="clearbag" type="clearbag_vision_node" name="clearbag_vision_node" output="screen" required="true">
    <param name="planner" value="$(arg planner)"/>
    <param name="planner_model" value="$(arg model)"/>
    <param name="camera_model/model" value="pinhole" unless="$(eval arg('camera_pose') == '')"/>
    <param name="camera_model/pose_source" value="file" unless="$(eval arg('camera_pose') == '')"/>
    <param name="camera_model/pose_file" value="$(arg camera_pose)" unless="$(eval arg('camera_pose') == '')"/>
  </node>
  <node pkg="clearbag" type="clearbag_control_node" name="clearbag_control_node" output="screen" required="true">
    <param name="robot/gripper" value="$(arg gripper)"/>
    <param name="robot/guard/velocity_scale" value="$(arg velocity_scale)"/>
    <param name="robot/dry_run" value="$(arg dry_run)"/>
    <param name="behaviour" value="$(arg behaviour)"/>
    <param name="calibration_views/pose_file" value="$(arg calibration_poses)"/>
    <param name="calibration_views/output_dir" value="$(arg calibration_views)"/>
    <rosparam param="hover/p_W_table" subst_value="true">$(arg hover_point)</rosparam>
  </node>
  <param name="/clearbag_cell/preset" value="$(arg cell)"/>
  <node pkg="rviz" type="rviz" name="clearbag_rviz" args="-d $(find clearbag)/config/clearbag.rviz" if="$(arg rviz)"/>

  <include file="$(find clearbag)/launch/record.launch" if="$(arg record)">
    <arg name="bag" value="$(arg bag)"/>
  </include>
</launch>
