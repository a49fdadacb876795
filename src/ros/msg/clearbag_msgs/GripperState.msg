# Parallel-gripper state.
Header header
float64 opening_m   # distance between the fingertip faces [m]
float64 force_n     # squeeze force the fingers feel [N] (0 where unknown)
float64 time_s      # the state's time [s] at full double precision (the lock-step simulation: its
                    # times are sums of physics steps, the header's whole nanoseconds round them); 0 = not given
