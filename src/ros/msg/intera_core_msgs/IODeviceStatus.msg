## Status of an Intera IO device (for example /io/end_effector/<name>/state); Rethink's fields.
time time                # creation time
IOComponentStatus device # the device itself
IODataStatus[] ports     # port values
IODataStatus[] signals   # signal values (the gripper's position_response_m, force_response_n, ...)
time[] commands          # times of recent commands
string[] responses       # responses to recent commands
