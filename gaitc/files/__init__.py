"""Files: every input read safely and every output written whole; gaits, profiles and sequences read.

In: paths and the text of YAML, JSON and CSV files (gait files, robot profiles, compiled sequences)
and the values a user types (``--set``, options). Out: a checked, frozen ``Profile``; gait
documents as mappings that remember each value's file, line and column (``reader``, ``source``);
quantities in SI (``units``, held to the bounds in ``limits``); a ``Trajectory`` read back from a
compiled sequence (``sequence_io``); a Profile as a document (``profile_io``). ``fileio`` is the one
write path (atomic, symlinks kept, devices written in place).
"""
