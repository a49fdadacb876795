# Intera's collision detection on /robot/limb/right/collision_detection_state: true while the
# robot detects a collision of the arm.
std_msgs/Header header
bool collision_state
