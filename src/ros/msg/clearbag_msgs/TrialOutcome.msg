# The outcome of one grasp trial, as reported by the (simulated) world.
Header header
uint32 trial            # trial index within the run
string outcome          # "success", "miss", "dropped", "timeout", "aborted"
bool success            # true when the bag was lifted and held
float64 lift_height_m   # how high the bag ended above the table [m]
float64 duration_s      # time from start signal to outcome [s]
string detail           # free text for logs
