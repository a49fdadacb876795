<!-- The whole clearbag graph without hardware: clearbag_sim_node stands in for the Sawyer and the
     RealSense (see docs/ros.md for what it simulates). roslaunch starts a master when none runs.
     Start moving:  rostopic pub -1 /clearbag/start std_msgs/Empty
     Args: planner (classical | classical-exact | classical-depth | border | learned), model (learned: its file), behaviour (grasp | home), seed, record (true: rosbag of the run), bag,
     world (kinematic | mujoco: the MuJoCo world, on simulated time: /use_sim_time is set and the
     sim node publishes /clock), sim_bag (mujoco: flat | crumpled), lockstep (mujoco: true = the
     nodes step with the sim node and the trial is the full-fidelity `clearbag sim trial`'s, bit for
     bit; docs/ros.md "Lock-step"), sim_config (mujoco: a system configuration file, `clearbag
     config print`'s form, whose sim section builds the world; "" = the defaults). -->
<launch>
  <arg name="planner" default="classical"/>
  <arg name="model" default=""/>  <!-- planner learned: its model file ("" = the default model) -->
  <arg name="behaviour" default="grasp"/>
  <arg name="seed" default="0"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="/tmp/clearbag_sim_run.bag"/>
  <arg name="params" default="$(find clearbag)/config/ros.yaml"/>
  <arg name="world" default="kinematic"/>
  <arg name="sim_bag" default="crumpled"/>
  <arg name="lockstep" default="false"/>
  <arg name="sim_config" default=""/>

  <rosparam command="load" file="$(arg params)"/>
  <param name="/use_sim_time" value="true" if="$(eval arg('world') == 'mujoco')"/>

  <node pkg="clearbag" type="clearbag_sim_node" name="clearbag_sim_node" output="screen" required="true">
    <param name="seed" value="$(arg seed)"/>
    <param name="world" value="$(arg world)"/>
    <param name="bag" value="$(arg sim_bag)"/>
    <param name="config" value="$(arg sim_config)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="max_real_time_factor" value="0" if="$(arg lockstep)"/>
  </node>
  <node pkg="clearbag" type="clearbag_vision_node" name="clearbag_vision_node" output="screen" required="true">
    <param name="planner" value="$(arg planner)"/>
    <param name="planner_model" value="$(arg model)"/>
    <!-- the simulated camera publishes camera_info and its own scale: map pixels with it -->
    <param name="camera_model/model" value="pinhole"/>
    <!-- world:=mujoco: module sim's camera (CameraParams: 0.45 m from (0.545, 0.086, -0.015),
         tilted 30 deg toward +y_W), as clearbag_sim_node logs it at start -->
    <rosparam param="camera_model/camera_eye_W" if="$(eval arg('world') == 'mujoco')">[0.545, -0.13900047716317129, 0.37471115621232254]</rosparam>
    <rosparam param="camera_model/camera_target_W" if="$(eval arg('world') == 'mujoco')">[0.545, 0.086, -0.015]</rosparam>
    <param name="lockstep" value="$(arg lockstep)"/>
  </node>
  <node pkg="clearbag" type="clearbag_control_node" name="clearbag_control_node" output="screen" required="true">
    <param name="behaviour" value="$(arg behaviour)"/>
    <param name="robot/guard/velocity_scale" value="1.0"/>  <!-- the simulation runs at the paper's speeds -->
    <param name="robot/lockstep" value="true" if="$(arg lockstep)"/>
    <param name="robot/rate_hz" value="200.0" if="$(arg lockstep)"/>
  </node>

  <include file="$(find clearbag)/launch/record.launch" if="$(arg record)">
    <arg name="bag" value="$(arg bag)"/>
  </include>
</launch>
