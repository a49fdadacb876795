# State of clearbag_control_node, published with every command cycle.
Header header
string state            # "waiting_for_start", "running", "stopping", "stopped"
string stop_reason      # why the node stopped ("" while running)
string behaviour        # "grasp" or "home"
string phase            # the behaviour's phase ("homing", "collecting", "pre_grasp", ..., "done", "aborted")
float64 move_duration_s # the executor's last move's duration after the speed caps (in "lift": the lift's) [s]
float64 joint_state_age_s   # age of the latest joint state at this cycle [s]
uint64 cycles           # command cycles so far
uint64 rejected_joint_states   # joint state messages rejected (NaN, wrong names, over limit)
uint64 rejected_proposals      # proposals rejected (NaN, no pose, outside workspace)
bool decided                      # grasp behaviour: the de-noiser has decided on a grasp
geometry_msgs/Point decision_p_WG # the decided grasp point in W [m] (valid when decided)
float64 decision_theta_rad        # its grasp-line yaw about +z_W [rad]
float64 decision_time_s           # from the first proposal to the deciding one (frame stamps) [s]
uint32 decision_window_size       # proposals in the de-noiser's window then
