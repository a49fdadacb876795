# Parallel-gripper state.
Header header
float64 opening_m   # distance between the fingertip faces [m]
float64 force_n     # squeeze force the fingers feel [N] (0 where unknown)
