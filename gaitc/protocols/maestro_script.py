# Pololu Maestro script language: the size of its compiled bytecode (User's Guide 0J40, section 6).
#
#   script  := token*            whitespace-separated, case-insensitive, '#' comments to end of line
#   token   := integer (0-65535, decimal or 0x hex) | command | BEGIN | WHILE | REPEAT | IF | ELSE
#            | ENDIF | GOTO label | label ':' | SUB name | name (a call)
#
# Bytecode sizes, following Pololu's compiler (the Maestro Control Center's Bytecode assembly):
#   a run of consecutive integers is one instruction: one value -> 2 bytes (<= 255) or 3 bytes;
#   several values -> 2 + n bytes (all <= 255, LITERAL8_N) or 2 + 2n bytes (LITERAL_N);
#   the run is broken by any command, call, label, BEGIN, SUB, ... (labels and SUB take 0 bytes);
#   a command: 1 byte; WHILE, REPEAT, IF, ELSE, GOTO: a 3-byte jump;
#   a call to one of the first 128 subroutines defined: 1 byte; to a later one (Mini only): 3 bytes.
# Limits: Micro Maestro 1024 bytes, 32 literals in a row, 128 subroutines, no PWM/PEEK/POKE/
# SERIAL_SEND_BYTE; Mini Maestro 12/18/24: 8192 bytes, 126 literals in a row.
"""Compute the compiled size of a Maestro script exactly, without a Maestro or its Control Center."""

from __future__ import annotations

import re
from dataclasses import dataclass

COMMANDS = frozenset([
    "QUIT", "RETURN", "DELAY", "GET_MS", "DEPTH", "DROP", "DUP", "OVER", "PICK", "SWAP", "ROT", "ROLL",
    "BITWISE_NOT", "BITWISE_AND", "BITWISE_OR", "BITWISE_XOR", "SHIFT_RIGHT", "SHIFT_LEFT",
    "LOGICAL_NOT", "LOGICAL_AND", "LOGICAL_OR", "NEGATE", "PLUS", "MINUS", "TIMES", "DIVIDE", "MOD",
    "POSITIVE", "NEGATIVE", "NONZERO", "EQUALS", "NOT_EQUALS", "MIN", "MAX", "LESS_THAN",
    "GREATER_THAN", "SERVO", "SERVO_8BIT", "SPEED", "ACCELERATION", "GET_POSITION", "GET_MOVING_STATE",
    "LED_ON", "LED_OFF", "PWM", "PEEK", "POKE", "SERIAL_SEND_BYTE"
])
MINI_ONLY = frozenset({"PWM", "PEEK", "POKE", "SERIAL_SEND_BYTE"})
RESERVED = frozenset({"LITERAL", "LITERAL8", "LITERAL_N", "LITERAL8_N", "JUMP", "JUMP_Z", "CALL"})
KEYWORDS = frozenset({"GOTO", "SUB", "BEGIN", "WHILE", "REPEAT", "IF", "ENDIF", "ELSE"})
ONE_BYTE_CALLS = 128
_LITERAL = re.compile(r"^(?:-?[0-9.]+|0X[0-9A-F.]+)$")


class ScriptError(ValueError):
    """The script would not compile (the message says which token, on which line)."""


@dataclass(frozen=True)
class ScriptSize:
    """bytes: compiled bytecode size; subroutines: names in definition order (0, 1, ... for 0xA7)."""

    bytes: int
    subroutines: tuple[str, ...]


def _literal_run_size(values: list[int]) -> int:
    wide = any(v > 255 for v in values)
    if len(values) == 1:
        return 3 if wide else 2
    return 2 + (2 if wide else 1) * len(values)


def compiled_size(script: str, mini: bool = True) -> ScriptSize:
    """Size in bytes of ``script`` compiled for a Mini (``mini``) or the Micro Maestro."""
    items: list[tuple[str, object]] = []  # ("lit", [values]) | ("size", n) | ("call", name) | ("sub", name)
    blocks: list[str] = []
    max_literals = 126 if mini else 32
    mode = "normal"
    for number, line in enumerate(script.splitlines(), 1):
        for token in line.split("#", 1)[0].split():
            word = token.upper()
            where = f"line {number}: {token!r}"
            if mode == "goto":
                items.append(("size", 3))
                mode = "normal"
                continue
            if mode == "sub":
                if _LITERAL.match(word) or word in COMMANDS or word in RESERVED or word in KEYWORDS:
                    raise ScriptError(f"{where} is not a valid subroutine name")
                items.append(("sub", word))
                mode = "normal"
                continue
            if _LITERAL.match(word):
                try:
                    value = int(word, 16) if word.startswith("0X") else int(word)
                except ValueError:
                    raise ScriptError(f"{where} must be an integer") from None
                if not 0 <= value <= 65535:
                    raise ScriptError(f"{where} is outside 0-65535")
                if items and items[-1][0] == "lit":
                    run = items[-1][1]
                    assert isinstance(run, list)
                    run.append(value)
                    if len(run) > max_literals:
                        raise ScriptError(f"{where}: more than {max_literals} literals in a row")
                else:
                    items.append(("lit", [value]))
            elif word == "GOTO":
                mode = "goto"
            elif word == "SUB":
                mode = "sub"
            elif word.endswith(":"):
                items.append(("size", 0))
            elif word == "BEGIN":
                blocks.append("begin")
                items.append(("size", 0))
            elif word == "WHILE":
                if not blocks or blocks[-1] != "begin":
                    raise ScriptError(f"{where}: WHILE outside BEGIN...REPEAT")
                items.append(("size", 3))
            elif word == "REPEAT":
                if not blocks or blocks.pop() != "begin":
                    raise ScriptError(f"{where}: REPEAT without BEGIN")
                items += [("size", 3), ("size", 0)]
            elif word == "IF":
                blocks.append("if")
                items += [("size", 0), ("size", 3)]
            elif word == "ELSE":
                if not blocks or blocks.pop() != "if":
                    raise ScriptError(f"{where}: ELSE without IF")
                blocks.append("else")
                items += [("size", 3), ("size", 0), ("size", 0)]
            elif word == "ENDIF":
                if not blocks or blocks.pop() not in ("if", "else"):
                    raise ScriptError(f"{where}: ENDIF without IF")
                items.append(("size", 0))
            elif word in RESERVED:
                raise ScriptError(f"{where} may not be used directly in a script")
            elif word in COMMANDS:
                if word in MINI_ONLY and not mini:
                    raise ScriptError(f"{where} is only available on the Mini Maestro 12, 18 and 24")
                items.append(("size", 1))
            else:
                items.append(("call", word))
    if blocks:
        raise ScriptError(f"a {blocks[-1].upper()} block was never closed")
    subs = [str(name) for kind, name in items if kind == "sub"]
    if len(set(subs)) != len(subs):
        raise ScriptError("a subroutine is defined twice")
    if not mini and len(subs) > ONE_BYTE_CALLS:
        raise ScriptError(f"{len(subs)} subroutines; the Micro Maestro allows {ONE_BYTE_CALLS}")
    index = {name: i for i, name in enumerate(subs)}
    total = 0
    for kind, item in items:
        if kind == "lit":
            assert isinstance(item, list)
            total += _literal_run_size(item)
        elif kind == "size":
            assert isinstance(item, int)
            total += item
        elif kind == "call":
            assert isinstance(item, str)
            if item not in index:
                raise ScriptError(f"unknown command or subroutine {item.lower()!r}")
            total += 1 if index[item] < ONE_BYTE_CALLS else 3
    return ScriptSize(total, tuple(s.lower() for s in subs))
