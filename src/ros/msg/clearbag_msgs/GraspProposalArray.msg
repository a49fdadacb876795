# Everything one planner found in one camera frame, best first.
# header.stamp: stamp of the camera frame; header.frame_id: the robot base frame W.
Header header
string planner
clearbag_msgs/GraspProposal[] proposals   # best first; empty = no grasp
string no_grasp_reason                    # why nothing was found, when proposals is empty
float64 plan_time_s                       # wall time the planner took [s]
float64 frame_age_s                       # age of the frame when planning finished [s]
uint64 frames_received                    # synchronised colour(+depth) pairs the node received so far
uint64 frames_planned                     # frames planned so far by this node
uint64 frames_dropped_stale               # frames dropped because they were older than max_frame_age_s
uint64 frames_dropped_unsynced            # colour/depth pairs dropped for stamp skew or size mismatch
uint64 frames_dropped_invalid             # frames dropped because they failed validation
float64 frame_stamp_s                     # the frame's stamp [s] at full double precision (header.stamp is
                                          # rounded to 1 ns; the lock-step simulation's times are doubles)
