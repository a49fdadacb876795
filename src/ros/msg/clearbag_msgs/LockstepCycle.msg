# One command cycle of clearbag_control_node in lock-step mode (simulation only: robot/lockstep
# true, on /use_sim_time; docs/ros.md "Lock-step"). Published right after the cycle's
# intera_core_msgs/JointCommand, with the same stamp: the stamp of the joint state the cycle was
# computed from. The sim node applies the cycle's command and gripper command at that step.
Header header
bool gripper_commanded        # the behaviour commanded the gripper in this cycle
float64 gripper_opening_m     # that command (valid when gripper_commanded) [m]
float64 gripper_max_force_n   # [N]
bool trial_finished           # the grasp pipeline's run has ended (its outcome: ControlStatus)
