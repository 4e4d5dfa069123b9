"""Every input file read safely, and YAML traced to its file, line and column.

``read_bounded`` is the one way gaitc reads a file it is given (gait, profile, ``use:`` target,
compiled sequence): only a regular file (a FIFO would block, a device never ends), its size checked
after opening and before reading, and never more than the limit read.

YAML mappings load as ``Mapping`` (a dict that remembers where each key and value stood), sequences
as ``Sequence`` (a list that remembers where each item stood). Only plain values are built (text,
finite numbers of bounded size, true/false, null, lists, mappings): a tag that would construct an
object, duplicate keys, binary content, nesting deeper than ``MAX_DEPTH``, recursive aliases and
alias bombs (more than ``MAX_NODES`` values once aliases are expanded) are an ``InputError``
naming the place.
"""

from __future__ import annotations

import importlib
import math
import os
import re
import stat
from typing import TYPE_CHECKING

import yaml

from gaitc.errors import InputError, Location
from gaitc.files.fileio import note_input

if TYPE_CHECKING:
    from pathlib import Path

MAX_FILE_BYTES = 256_000  # a gait or profile file (the built-in ones are 1-3 kB; PyYAML reads ~50 kB/s at worst)
MAX_NODES = 100_000  # values in one document, aliases expanded (a 255-link profile has about 5,000)
MAX_DEPTH = 64  # nesting of mappings and lists (the schemas need 5)
MAX_NUMBER = 1e15  # largest magnitude of a number in a file (exact as a float, far beyond any gait value)

_YAML = "tag:yaml.org,2002:"
_PLAIN_SCALARS = {_YAML + name for name in ("str", "int", "float", "bool", "null", "timestamp")}


class Mapping(dict):
    """A dict whose ``where(key)`` gives the location of a key's value."""

    location: Location
    locations: dict

    def where(self, key: str) -> Location:
        return self.locations.get(key, self.location)


class Sequence(list):
    """A list whose ``where(i)`` gives the location of item i."""

    location: Location
    locations: list

    def where(self, index: int) -> Location:
        return self.locations[index] if 0 <= index < len(self.locations) else self.location


# -- reading files --------------------------------------------------------------------------------

def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _refuse_special(mode: int, where: Location) -> None:
    if not stat.S_ISREG(mode):
        raise InputError(f"{_kind(mode)}, not a regular file: gaitc reads its inputs only from regular files",
                         where)


def read_bounded(path: str | Path, limit: int) -> bytes:
    """The bytes of the regular file at ``path``, refused (``InputError``) if it holds more than
    ``limit`` bytes, is not a regular file (directory, FIFO, device, socket), or cannot be read.

    The kind is checked before opening (opening a serial device can reset the board behind it) and
    again on the open descriptor; the open never blocks (``O_NONBLOCK``), and at most ``limit + 1``
    bytes are read, so a file that grows meanwhile is refused too.
    """
    where = Location(str(path))
    try:
        _refuse_special(os.stat(path).st_mode, where)
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise InputError("no such file", where) from None
    except PermissionError:
        raise InputError("cannot read the file: permission denied", where) from None
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror or exc}", where) from None
    except ValueError:  # a NUL byte in the name
        raise InputError("the file name contains a NUL character", Location(repr(str(path))[1:-1])) from None
    try:
        info = os.fstat(fd)
        _refuse_special(info.st_mode, where)
        if info.st_size > limit:
            raise InputError(f"the file is {info.st_size:,} bytes; the limit is {limit:,} bytes", where)
        chunks, total = [], 0
        while total <= limit:
            chunk = os.read(fd, min(limit + 1 - total, 1 << 20))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
        if total > limit:
            raise InputError(f"the file grew beyond the limit of {limit:,} bytes while being read", where)
        note_input(path)  # no output of this run may replace it
        return b"".join(chunks)
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror or exc}", where) from None
    finally:
        os.close(fd)


def line_column(text: str | bytes, offset: int) -> tuple[int, int]:
    """1-based (line, column) of ``offset`` in ``text``."""
    if isinstance(text, bytes):
        count, last = text.count(b"\n", 0, offset), text.rfind(b"\n", 0, offset)
    else:
        count, last = text.count("\n", 0, offset), text.rfind("\n", 0, offset)
    return count + 1, offset - (last + 1) + 1


def decode_text(data: bytes, file: str) -> str:
    """``data`` as UTF-8 text (a BOM allowed); binary content is an error at its line and column."""
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line, col = line_column(data, exc.start)
        raise InputError(f"not UTF-8 text (byte 0x{data[exc.start]:02x}): is this a binary file?",
                         Location(file, line, col)) from None
    nul = text.find("\x00")
    if nul >= 0:
        line, col = line_column(text, nul)
        raise InputError("a NUL character: is this a binary file?", Location(file, line, col))
    return text


# -- JSON -----------------------------------------------------------------------------------------

class _Refused(Exception):
    def __init__(self, message: str, pattern: bytes) -> None:
        self.message, self.pattern = message, pattern


def _long_int(digits: str) -> int:
    if len(digits.lstrip("-")) > 308:
        raise _Refused(f"a number with {len(digits)} digits", rb"-?\d{309,}")
    return int(digits)


def _float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _Refused(f"{text[:40]} is not a finite number", re.escape(text.encode()))
    return value


def _constant(name: str) -> float:
    raise _Refused(f"{name} is not a finite number", rb"(?<![\w\"])" + name.encode() + rb"(?![\w\"])")


def _too_deep(text: str, limit: int = 200) -> int:
    """The offset where ``text``'s JSON nesting first passes ``limit`` (0 if it never does)."""
    depth = 0
    for token in re.finditer(r'[\[{]|[\]}]|"(?:\\.|[^"\\])*"', text):
        if token[0] in "[{":
            depth += 1
            if depth > limit:
                return token.start()
        elif token[0] in "]}":
            depth -= 1
    return 0


def parse_json(data: bytes, file: str) -> object:
    """``data`` parsed as JSON: UTF-8, numbers finite (no NaN or Infinity), whole numbers read as floats
    and at most 308 digits long, nesting bounded by Python's recursion limit; every refusal is an
    ``InputError`` at the line and column of the cause."""
    import json

    text = decode_text(data, file)
    try:
        return json.loads(text, parse_int=_long_int, parse_float=_float, parse_constant=_constant)
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc.msg}", Location(file, exc.lineno, exc.colno)) from None
    except RecursionError:
        line, col = line_column(text, _too_deep(text))
        raise InputError("nested too deeply", Location(file, line, col)) from None
    except _Refused as exc:
        found = re.search(exc.pattern, data)
        line, col = line_column(data, found.start()) if found else (0, 0)
        raise InputError(exc.message, Location(file, line, col)) from None


# -- YAML -----------------------------------------------------------------------------------------

def _loc(file: str, node: yaml.Node | yaml.Event, key: str) -> Location:
    mark = node.start_mark
    assert mark is not None  # the composer marks every node and event
    return Location(file, mark.line + 1, mark.column + 1, key)


def _join(path: str, key: object) -> str:
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else str(key)


if TYPE_CHECKING:
    class _Composer(yaml.parser.Parser, yaml.composer.Composer):
        pass
else:
    _Composer = object  # a mixin: the loaders below put it before PyYAML's Composer


class _Bounded(_Composer):
    """PyYAML's composer, bounded: nesting at most ``MAX_DEPTH``, no alias inside its own anchor."""

    def _bound(self, file: str) -> None:
        self.file = file
        self.depth = 0
        self.open_anchors: set[str] = set()
        self.aliased = False  # without aliases the composed size and depth are the built ones

    def compose_node(self, parent: yaml.Node | None, index: int) -> yaml.Node | None:
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            self.aliased = True
            if event.anchor in self.open_anchors:
                raise InputError(f"the alias *{event.anchor} lies inside its own anchor &{event.anchor} "
                                 "(a recursive structure)", _loc(self.file, event, ""))
            return super().compose_node(parent, index)
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise InputError(f"nested more than {MAX_DEPTH} levels deep", _loc(self.file, event, ""))
        anchor = getattr(event, "anchor", None)
        if anchor is not None:
            self.open_anchors.add(anchor)
        try:
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1
            self.open_anchors.discard(anchor)


class _PyLoader(_Bounded, yaml.SafeLoader):
    def __init__(self, text: str, file: str) -> None:
        yaml.SafeLoader.__init__(self, text)
        self._bound(file)


try:
    from yaml._yaml import CParser as _CParser  # what yaml.cyaml uses; absent without libyaml
    _LIBYAML = True
except ImportError:  # pragma: no cover
    _LIBYAML = False

if _LIBYAML:
    class _CLoader(_Bounded, yaml.composer.Composer, _CParser, yaml.resolver.Resolver):
        """libyaml's scanner and parser (iterative, 20x faster) under the same bounded Python composer."""

        def __init__(self, text: str, file: str) -> None:
            _CParser.__init__(self, text)
            yaml.composer.Composer.__init__(self)
            yaml.resolver.Resolver.__init__(self)
            self._bound(file)

    _Loader: type = _CLoader
else:  # pragma: no cover - PyYAML built without libyaml
    _Loader = _PyLoader


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [part for pair in node.value for part in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _key_of(parent: yaml.Node, index: int, path: str) -> str:
    if isinstance(parent, yaml.MappingNode):
        key = parent.value[index // 2][0]
        return _join(path, key.value if isinstance(key, yaml.ScalarNode) else "?")
    return _join(path, index)


def _bound_expansion(root: yaml.Node, file: str) -> None:
    """Refuse a document whose aliases expand it beyond ``MAX_NODES`` values or ``MAX_DEPTH`` levels,
    before anything is built: sizes and depths of the node graph, each node measured once."""
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, ready = stack.pop()
        if id(node) in size:
            continue
        children = _children(node)
        if not ready:
            stack.append((node, True))
            stack.extend((child, False) for child in children if id(child) not in size)
            continue
        size[id(node)] = min(1 + sum(size[id(c)] for c in children), MAX_NODES + 1)
        depth[id(node)] = min(1 + max((depth[id(c)] for c in children), default=0), MAX_DEPTH + 1)
    for measure, limit, what in ((size, MAX_NODES, f"more than {MAX_NODES:,} values (an alias bomb?)"),
                                 (depth, MAX_DEPTH, f"nested more than {MAX_DEPTH} levels deep")):
        if measure[id(root)] <= limit:
            continue
        node, path, level = root, "", 1
        while True:  # down to the innermost value that is still over the limit: where the aliases pile up
            children = _children(node)
            over = [i for i, c in enumerate(children) if measure[id(c)] > (limit if measure is size else limit - level)]
            if not over or (measure is depth and level > limit):
                break
            node, path, level = children[over[0]], _key_of(node, over[0], path), level + 1
        raise InputError(f"once its aliases are expanded, the document is {what}", _loc(file, node, path))


class _Builder:
    def __init__(self, file: str) -> None:
        self.file = file
        self._constructor = yaml.SafeLoader.__new__(yaml.SafeLoader)
        yaml.constructor.SafeConstructor.__init__(self._constructor)

    def build(self, node: yaml.Node, path: str) -> object:
        if isinstance(node, yaml.MappingNode):
            return self._mapping(node, path)
        if isinstance(node, yaml.SequenceNode):
            if node.tag != _YAML + "seq":
                self._refuse_tag(node, path)
            out = Sequence()
            out.location = _loc(self.file, node, path)
            out.locations = []
            for i, item in enumerate(node.value):
                out.locations.append(_loc(self.file, item, _join(path, i)))
                out.append(self.build(item, _join(path, i)))
            return out
        return self._scalar(node, path)

    def _refuse_tag(self, node: yaml.Node, path: str) -> None:
        raise InputError(f"the tag {node.tag!r} is not allowed: gait and profile files hold plain values only "
                         "(text, numbers, true/false, lists and mappings)", _loc(self.file, node, path))

    def _scalar(self, node: yaml.Node, path: str) -> object:
        if not isinstance(node, yaml.ScalarNode) or node.tag not in _PLAIN_SCALARS:
            self._refuse_tag(node, path)
        where = _loc(self.file, node, path)
        if node.tag == _YAML + "str" or node.tag == _YAML + "timestamp":
            return str(node.value)  # a date stays the text it was written as
        try:
            value = self._constructor.construct_object(node, deep=True)
        except Exception:  # any failure of PyYAML's scalar constructors is bad input
            what = {"int": "a whole number", "float": "a number", "bool": "true or false", "null": "null"}
            raise InputError(f"cannot read {node.value[:40]!r} as {what[node.tag[len(_YAML):]]}", where) from None
        if isinstance(value, float) and not math.isfinite(value):
            raise InputError(f"{node.value!r} is not a finite number", where)
        if isinstance(value, (int, float)) and not isinstance(value, bool) and abs(value) > MAX_NUMBER:
            shown = node.value if len(node.value) <= 24 else f"{node.value[:12]}...({len(node.value)} digits)"
            raise InputError(f"the number {shown} is too large (at most {MAX_NUMBER:g} in magnitude)", where)
        return value

    def _mapping(self, node: yaml.MappingNode, path: str) -> Mapping:
        if node.tag != _YAML + "map":
            self._refuse_tag(node, path)
        out = Mapping()
        out.location = _loc(self.file, node, path)
        out.locations = {}
        merges: list[yaml.Node] = []
        for key_node, value_node in node.value:
            if key_node.tag == _YAML + "merge":
                merges.append(value_node)
                continue
            if not isinstance(key_node, yaml.ScalarNode):
                raise InputError("a key must be a plain word", _loc(self.file, key_node, path))
            key = self._scalar(key_node, path)
            if not isinstance(key, (str, int)) or isinstance(key, bool):
                raise InputError(f"the key {key!r} must be a word", _loc(self.file, key_node, path))
            sub = _join(path, key)
            if key in out:
                raise InputError(
                    f"duplicate key {key!r} (first at line {out.locations[key].line})",
                    _loc(self.file, key_node, sub),
                )
            out.locations[key] = _loc(self.file, value_node, sub)
            out[key] = self.build(value_node, sub)
        for merge in merges:  # `<<: *base` or `<<: [*a, *b]`: keys written here win, then earlier sources
            sources = merge.value if isinstance(merge, yaml.SequenceNode) else [merge]
            for source in sources:
                if not isinstance(source, yaml.MappingNode):
                    raise InputError("`<<` merges a mapping (or a list of mappings) into this one",
                                     _loc(self.file, source, _join(path, "<<")))
                built = self._mapping(source, path)
                for key, value in built.items():
                    if key not in out:
                        out[key] = value
                        out.locations[key] = built.where(key)
        return out


_FLOW = re.compile(r"""[\[\]{}]|"(?:\\.|[^"\\\n])*"|'(?:''|[^'\n])*'|(?:^|(?<=\s))#[^\n]*""", re.M)


def _flow_depth(text: str, file: str) -> None:
    """Refuse flow brackets nested deeper than ``MAX_DEPTH`` before PyYAML's scanner looks ahead
    through them (a cost that grows with the depth)."""
    depth = 0
    for token in _FLOW.finditer(text):
        char = token[0][0]
        if char in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                line, col = line_column(text, token.start())
                raise InputError(f"nested more than {MAX_DEPTH} levels deep", Location(file, line, col))
        elif char in "]}":
            depth = max(depth - 1, 0)


def load_yaml_text(text: str, file: str) -> object:
    """Parse one YAML document from ``text`` into Mapping/Sequence/scalars with locations."""
    if len(text) > MAX_FILE_BYTES:
        raise InputError(f"the file is larger than {MAX_FILE_BYTES:,} bytes", Location(file))
    nul = text.find("\x00")
    if nul >= 0:
        line, col = line_column(text, nul)
        raise InputError("a NUL character: is this a binary file?", Location(file, line, col))
    _flow_depth(text, file)
    try:
        loader = _Loader(text, file)
        try:
            node = loader.get_single_node()
            aliased = loader.aliased
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = Location(file, mark.line + 1, mark.column + 1) if mark else Location(file)
        raise InputError(f"not valid YAML: {exc.problem or exc.context}", where) from None
    except yaml.reader.ReaderError as exc:
        line, col = line_column(text, exc.position)
        char = exc.character if isinstance(exc.character, int) else ord(str(exc.character)[:1] or "\0")
        raise InputError(f"not valid YAML: the character U+{char:04X} is not allowed (is this a binary file?)",
                         Location(file, line, col)) from None
    except UnicodeEncodeError as exc:  # a lone surrogate in text that did not come from a file
        line, col = line_column(text, exc.start)
        raise InputError("not valid text: a lone surrogate character", Location(file, line, col)) from None
    except yaml.YAMLError as exc:
        raise InputError(f"not valid YAML: {exc}", Location(file)) from None
    if node is None:
        raise InputError("the file is empty", Location(file))
    if aliased:
        _bound_expansion(node, file)
    return _Builder(file).build(node, "")


def read_yaml(path: str | Path) -> tuple[object, str]:
    """The parsed YAML file at ``path`` and the SHA-256 (hex) of the bytes it was parsed from."""
    data = read_bounded(path, MAX_FILE_BYTES)
    return load_yaml_text(decode_text(data, str(path)), str(path)), sha256_hex(data)


def sha256_hex(data: bytes) -> str:
    """The SHA-256 of ``data`` in hex, from the interpreter's own module where it has one (as the
    standard library's ``random`` takes its SHA-512): importing hashlib loads OpenSSL, ~3 ms of a
    check's start, for a digest of a few kB."""
    for name in ("_sha2", "_sha256"):  # Python 3.12+, 3.10-3.11
        try:
            return str(importlib.import_module(name).sha256(data).hexdigest())
        except ImportError:
            continue
    import hashlib  # an interpreter built without its own SHA-2

    return hashlib.sha256(data).hexdigest()


def load_yaml_file(path: str | Path) -> object:
    """Read and parse a YAML file; a missing, unreadable, special or oversized file is an ``InputError``."""
    return read_yaml(path)[0]
