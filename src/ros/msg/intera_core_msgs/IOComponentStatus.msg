## Status of one Intera IO component (Rethink's field names and types).
string name      # component name
IOStatus status  # component status
