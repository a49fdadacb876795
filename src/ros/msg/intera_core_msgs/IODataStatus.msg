## Status of one Intera IO signal or port (Rethink's field names and types).
string name      # signal name, e.g. "position_response_m"
string format    # JSON object with at least "type" ("bool", "int", "float", ...)
string data      # JSON array with the value, e.g. "[0.041]"
IOStatus status  # signal status
