# clearbag_ros: ROS 1 nodes and messages (optional: CLEARBAG_WITH_ROS).
