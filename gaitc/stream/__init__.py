"""Live streaming to a serial servo controller (``gaitc stream``).

In: a ``Trajectory``, its ``Profile``, a wire target and a transport (a pyserial URL); out: frames
on the line at their deadlines, a summary of what was sent and read back, and, on any fault or
Ctrl-C, the defined safe state. Progress is reported to an object the CLI passes in.

- ``transport``: the serial line (any pyserial URL), failures as ``TransportError`` (exit 3)
- ``schedule``: frames on absolute deadlines from a monotonic clock; jitter, late and skipped frames
- ``safety``: the slow approach, the end and stop states, bus-servo torque
- ``verify``: error read-back (Maestro Get Errors, Dynamixel status packets)
- ``progress``: what the loop reports (frames, idle time, notes); the CLI's bar draws it
- ``session``: plan -> line budget -> run -> stop state -> summary (what the CLI calls)
"""
