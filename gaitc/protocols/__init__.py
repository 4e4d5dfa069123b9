"""Low-level encoders and decoders of the serial servo protocols gaitc speaks.

In: integers (servo numbers, bus IDs, positions in a protocol's units); out: the bytes of a frame
(and, back, the fields of a reply). The bottom of the targets stage: it imports nothing of gaitc
outside this package.

One module per protocol family; each is plain functions from integers to ``bytes`` (and back for
replies), with no knowledge of profiles or trajectories. The targets in ``gaitc.targets`` build
frames from these; ``gaitc stream`` and the virtual controller use the request/reply helpers.

- ``maestro``: Pololu Maestro compact and Pololu protocols, 14-bit packing, CRC-7, Mini SSC,
  replies (Get Position, Get Errors, Get Moving State).
- ``minissc``: Scott Edwards Mini SSC II (``FF servo position``).
- ``ssc32``: Lynxmotion SSC-32 ASCII group moves and queries.
- ``dynamixel``: ROBOTIS Protocol 2.0 (CRC-16, byte stuffing) and 1.0 (checksum); instruction
  packets and status-packet parsing.
- ``lx16a``: Hiwonder/LewanSoul LX-16A bus servos.

Byte-exact vectors for all of these are reproduced in ``tests/test_protocol_vectors.py``.
"""
