"""The virtual servo controller (``gaitc emulate``): a protocol decoder on a pseudo-terminal.

In: the bytes a host (``gaitc stream``, another program) writes to the pty and the Profile of the
robot emulated; out: decoded packets, the device's replies, range checks and a record file. It
reads the wire with its own decoders, never the encoders of ``gaitc.protocols``, so a test of one
against the other means something.

- ``decoders``: receive-side framers for every wire protocol, independent of the encoders
- ``controller``: device models (Maestro, Mini SSC II, SSC-32, Dynamixel 2.0/1.0, LX-16A), range
  checks against a profile, replies, injected faults
- ``server``: the pty and the loop feeding it
- ``record``: the record file, written atomically
"""
