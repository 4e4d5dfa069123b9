"""Text from files (gait, profile and joint names) on its way into a generated program."""

from __future__ import annotations


def ascii_printable(text: str) -> str:
    """``text`` with every character outside printable ASCII (0x20-0x7e) written as an escape.

    Line breaks and other controls become ``\\xNN``, other characters ``\\uNNNN``/``\\UNNNNNNNN``:
    the result stays on one line of any ASCII file, whatever the name held.
    """
    return "".join(c if " " <= c <= "~" else f"\\x{ord(c):02x}" if ord(c) < 0x100
                   else f"\\u{ord(c):04x}" if ord(c) < 0x10000 else f"\\U{ord(c):08x}" for c in text)
