# State of clearbag_control_node, published with every command cycle.
Header header
string state            # "waiting_for_start", "running", "stopping", "stopped"
string stop_reason      # why the node stopped ("" while running)
string behaviour        # "grasp", "home", "calibration_views" or "hover"
string phase            # for people: "homing", then the pipeline's ("perceiving", "executing", "finished")
                        # with the executor's phase while executing ("executing/pre_grasp", ...);
                        # calibration_views: "moving", "settling", "recording", "done", "refused", "failed";
                        # hover: "moving", "reached", "refused", "failed" (the report in abort_message)
float64 joint_state_age_s   # age of the latest joint state at this cycle [s]
uint64 cycles           # command cycles so far
uint64 rejected_joint_states   # joint state messages rejected (NaN, wrong names, over limit)
uint64 rejected_proposals      # proposals rejected (NaN, no pose, outside workspace)
bool decided                      # grasp behaviour: the de-noiser has decided on a grasp
geometry_msgs/Point decision_p_WG # the decided grasp point in W [m] (valid when decided)
float64 decision_theta_rad        # its grasp-line yaw about +z_W [rad]
float64 decision_time_s           # from the first proposal to the deciding one (frame stamps) [s]
uint32 decision_window_size       # proposals in the de-noiser's window then
bool chosen                       # a grasp was chosen for execution (the reachability choice)
geometry_msgs/Point grasp_p_WG    # the chosen grasp point in W [m] (valid when chosen)
float64 grasp_theta_rad           # its yaw [rad]
bool grasp_replaced               # the kinematic dry run replaced the decision by another cluster
bool finished                     # the pipeline's run has ended: its outcome below
string outcome                    # "running", "grasp_done", "no_grasp_found", "aborted"
string abort                      # the typed abort reason ("none", "closed_on_nothing", ...)
string abort_message              # the same for people
