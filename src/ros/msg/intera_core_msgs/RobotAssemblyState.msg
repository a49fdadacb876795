# The robot's top-level state on /robot/state (Intera). Field names, types, order and constant
# values are Intera's: the MD5 must match the robot's.
bool homed               # every joint homed
bool ready               # enabled and able to move (not homing)
bool enabled             # motors enabled
bool stopped             # an E-stop is asserted
bool error               # some component of the assembly reports an error
bool lowVoltage          # the robot runs in low-voltage mode

uint8  estop_button      # the red button's state:
  uint8   ESTOP_BUTTON_UNPRESSED = 0
  uint8   ESTOP_BUTTON_PRESSED   = 1
  uint8   ESTOP_BUTTON_UNKNOWN   = 2
  uint8   ESTOP_BUTTON_RELEASED  = 3
uint8  estop_source      # when stopped, what asserted the E-stop:
  uint8  ESTOP_SOURCE_NONE      = 0
  uint8  ESTOP_SOURCE_USER      = 1
  uint8  ESTOP_SOURCE_UNKNOWN   = 2
  uint8  ESTOP_SOURCE_FAULT     = 3
  uint8  ESTOP_SOURCE_ENGINE    = 4
