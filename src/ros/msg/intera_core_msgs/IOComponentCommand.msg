## Command to an Intera IO component (for example the end-effector /io/end_effector/<name>/command).
## Field names and types are Rethink's (intera_core_msgs, MD5 ede95ba2953dc221dc82cac20f697530).
time time      # creation time; the robot uses it as the command's sequence number
string op      # operation, e.g. "set"
string args    # JSON arguments of the operation
