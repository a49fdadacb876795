# One grasp proposal from a clearbag planner, for one camera frame.
# header.stamp: stamp of the camera frame it was planned on; header.frame_id: the robot base frame W
# that p_WG and theta_rad are expressed in (e.g. "base").
Header header
string planner            # planner name as on the command line ("classical", "learned", ...)
string image_frame_id     # frame_id of the colour image the pixel belongs to
float64 u_px              # pixel, u to the right [px]
float64 v_px              # pixel, v down [px]
float64 theta_image_rad   # undirected grasp-line angle in the image, CCW on screen from u, [0, pi) [rad]
bool has_score
float64 score             # planner confidence, higher is better (valid when has_score)
bool has_pose
geometry_msgs/Point p_WG  # grasp point in W [m] (valid when has_pose)
float64 theta_rad         # grasp-line yaw about +z_W, [0, pi) [rad] (valid when has_pose)
