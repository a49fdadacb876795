## Status of an Intera IO component or signal (Rethink's field names, types and constants).
string tag       # one of the constants below
string DOWN      = down
string READY     = ready
string BUSY      = busy
string UNREADY   = unready
string ERROR     = error
string id        # message id (for translated messages)
string detail    # optional detail
