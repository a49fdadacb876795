<!-- Records the topics of a clearbag run with rosbag (included by sawyer.launch and sim.launch
     with record:=true). Replay the camera offline with: `clearbag detect` with its bag option (FILE.bag) -->
<launch>
  <arg name="bag"/>
  <node pkg="rosbag" type="record" name="clearbag_record" output="screen"
        args="-O $(arg bag) --lz4
              /camera/color/image_raw /camera/aligned_depth_to_color/image_raw /camera/color/camera_info
              /robot/joint_states /robot/limb/right/joint_command
              /clearbag/proposals /clearbag/control_status
              /clearbag/gripper/command /clearbag/gripper/state"/>
</launch>
