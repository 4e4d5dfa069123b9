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
"""Compute the compiled size of a Maestro script exactly, without a Maestro or its Control Center.

The size model goes by instruction family, as the User's Guide's command reference (6.4) groups
them: literals (runs of integers), the keywords (control structures: jumps and the blocks they
open and close), the one-byte commands (control, timing, stack, mathematics, output), names
(labels, GOTO, SUB) and subroutine calls.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field

# the one-byte commands, by the command reference's families
COMMAND_FAMILIES = {
    "control": ("QUIT", "RETURN"),
    "timing": ("DELAY", "GET_MS"),
    "stack": ("DEPTH", "DROP", "DUP", "OVER", "PICK", "SWAP", "ROT", "ROLL"),
    "mathematics": ("BITWISE_NOT", "BITWISE_AND", "BITWISE_OR", "BITWISE_XOR", "SHIFT_RIGHT", "SHIFT_LEFT",
                    "LOGICAL_NOT", "LOGICAL_AND", "LOGICAL_OR", "NEGATE", "PLUS", "MINUS", "TIMES", "DIVIDE",
                    "MOD", "POSITIVE", "NEGATIVE", "NONZERO", "EQUALS", "NOT_EQUALS", "MIN", "MAX",
                    "LESS_THAN", "GREATER_THAN"),
    "output": ("SERVO", "SERVO_8BIT", "SPEED", "ACCELERATION", "GET_POSITION", "GET_MOVING_STATE", "LED_ON",
               "LED_OFF", "PWM", "PEEK", "POKE", "SERIAL_SEND_BYTE"),
}
COMMANDS = frozenset(word for family in COMMAND_FAMILIES.values() for word in family)
MINI_ONLY = frozenset({"PWM", "PEEK", "POKE", "SERIAL_SEND_BYTE"})
RESERVED = frozenset({"LITERAL", "LITERAL8", "LITERAL_N", "LITERAL8_N", "JUMP", "JUMP_Z", "CALL"})
KEYWORDS = frozenset({"GOTO", "SUB", "BEGIN", "WHILE", "REPEAT", "IF", "ENDIF", "ELSE"})
ONE_BYTE_CALLS = 128
JUMP = 3  # JUMP / JUMP_Z and their 2-byte address
_LITERAL = re.compile(r"^(?:-?[0-9.]+|0X[0-9A-F.]+)$")


class ScriptError(ValueError):
    """The script would not compile (the message says which token, on which line)."""


@dataclass(frozen=True)
class ScriptSize:
    """bytes: compiled bytecode size; subroutines: names in definition order (0, 1, ... for 0xA7)."""

    bytes: int
    subroutines: tuple[str, ...]


@dataclass(frozen=True)
class _Structure:
    """A control-structure keyword: the block it needs on top (``closes`` pops it, else it must
    only be there), the block it opens, its instructions' sizes (0: a jump target), the error."""

    needs: tuple[str, ...]
    closes: bool
    opens: str | None
    sizes: tuple[int, ...]
    error: str = ""


STRUCTURES = {
    "BEGIN": _Structure((), False, "begin", (0,)),
    "WHILE": _Structure(("begin",), False, None, (JUMP,), "WHILE outside BEGIN...REPEAT"),
    "REPEAT": _Structure(("begin",), True, None, (JUMP, 0), "REPEAT without BEGIN"),
    "IF": _Structure((), False, "if", (0, JUMP)),
    "ELSE": _Structure(("if",), True, "else", (JUMP, 0, 0), "ELSE without IF"),
    "ENDIF": _Structure(("if", "else"), True, None, (0,), "ENDIF without IF"),
}


def _literal_run_size(values: list[int]) -> int:
    wide = any(v > 255 for v in values)
    if len(values) == 1:
        return 3 if wide else 2
    return 2 + (2 if wide else 1) * len(values)


def _tokens(script: str) -> Iterator[tuple[str, str]]:
    """(upper-case token, 'line N: token') for every token outside comments."""
    for number, line in enumerate(script.splitlines(), 1):
        for token in line.split("#", 1)[0].split():
            yield token.upper(), f"line {number}: {token!r}"


@dataclass
class _Program:
    """The instructions read so far: literal runs (lists of values), fixed sizes (ints) and calls
    (names), in order; the open blocks; what the next token is (``operand``: a GOTO's label or a
    SUB's name)."""

    mini: bool
    items: list[list[int] | int | str] = field(default_factory=list)
    subs: list[str] = field(default_factory=list)
    blocks: list[str] = field(default_factory=list)
    operand: str | None = None

    def read(self, word: str, where: str) -> None:
        if self.operand == "GOTO":
            self.operand = None
            self.items.append(JUMP)
        elif self.operand == "SUB":
            self.operand = None
            self.subroutine(word, where)
        elif _LITERAL.match(word):
            self.literal(word, where)
        elif word in ("GOTO", "SUB"):
            self.operand = word
        elif word.endswith(":"):
            self.items.append(0)  # a label
        elif word in STRUCTURES:
            self.structure(STRUCTURES[word], where)
        elif word in RESERVED:
            raise ScriptError(f"{where} may not be used directly in a script")
        elif word in COMMANDS:
            self.command(word, where)
        else:
            self.items.append(word)  # a call, resolved at the end

    def literal(self, word: str, where: str) -> None:
        """An integer: it joins the run of integers before it, or starts one."""
        try:
            value = int(word, 16) if word.startswith("0X") else int(word)
        except ValueError:
            raise ScriptError(f"{where} must be an integer") from None
        if not 0 <= value <= 65535:
            raise ScriptError(f"{where} is outside 0-65535")
        run = self.items[-1] if self.items else None
        if not isinstance(run, list):
            self.items.append([value])
            return
        run.append(value)
        most = 126 if self.mini else 32
        if len(run) > most:
            raise ScriptError(f"{where}: more than {most} literals in a row")

    def structure(self, keyword: _Structure, where: str) -> None:
        """A keyword of a control structure: check and update the open blocks, add its jumps."""
        if keyword.needs:
            top = (self.blocks.pop() if keyword.closes else self.blocks[-1]) if self.blocks else None
            if top not in keyword.needs:
                raise ScriptError(f"{where}: {keyword.error}")
        if keyword.opens:
            self.blocks.append(keyword.opens)
        self.items.extend(keyword.sizes)

    def command(self, word: str, where: str) -> None:
        """A one-byte command (the Micro Maestro lacks a few)."""
        if word in MINI_ONLY and not self.mini:
            raise ScriptError(f"{where} is only available on the Mini Maestro 12, 18 and 24")
        self.items.append(1)

    def subroutine(self, word: str, where: str) -> None:
        """SUB's name: numbered in definition order; it takes no bytes but ends a literal run."""
        if _LITERAL.match(word) or word in COMMANDS or word in RESERVED or word in KEYWORDS:
            raise ScriptError(f"{where} is not a valid subroutine name")
        self.subs.append(word)
        self.items.append(0)

    def size(self) -> ScriptSize:
        """The whole program's size, once every block is closed and every call defined."""
        if self.blocks:
            raise ScriptError(f"a {self.blocks[-1].upper()} block was never closed")
        if len(set(self.subs)) != len(self.subs):
            raise ScriptError("a subroutine is defined twice")
        if not self.mini and len(self.subs) > ONE_BYTE_CALLS:
            raise ScriptError(f"{len(self.subs)} subroutines; the Micro Maestro allows {ONE_BYTE_CALLS}")
        index = {name: i for i, name in enumerate(self.subs)}
        return ScriptSize(sum(self._bytes(item, index) for item in self.items), tuple(s.lower() for s in self.subs))

    @staticmethod
    def _bytes(item: list[int] | int | str, index: dict[str, int]) -> int:
        if isinstance(item, list):
            return _literal_run_size(item)
        if isinstance(item, int):
            return item
        if item not in index:
            raise ScriptError(f"unknown command or subroutine {item.lower()!r}")
        return 1 if index[item] < ONE_BYTE_CALLS else 3  # CALL and a 2-byte address


def compiled_size(script: str, mini: bool = True) -> ScriptSize:
    """Size in bytes of ``script`` compiled for a Mini (``mini``) or the Micro Maestro."""
    program = _Program(mini)
    for word, where in _tokens(script):
        program.read(word, where)
    return program.size()
