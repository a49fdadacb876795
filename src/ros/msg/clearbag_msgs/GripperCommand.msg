# Parallel-gripper command: move the fingers to an opening, pushing with at most max_force_n.
Header header
float64 opening_m     # target distance between the fingertip faces [m], 0 = closed
float64 max_force_n   # force limit while closing [N]
