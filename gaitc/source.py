"""YAML read safely, with every value traced to its file, line and column.

Mappings load as ``Mapping`` (a dict that remembers where each key and value stood), sequences as
``Sequence`` (a list that remembers where each item stood). Only plain YAML types are built: a tag
that would construct a Python object, duplicate keys, oversized files and alias bombs are refused
with an ``InputError`` naming the place.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from gaitc.errors import InputError, Location
from gaitc.fileio import note_input

MAX_FILE_BYTES = 1_000_000
MAX_NODES = 200_000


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


def _loc(file: str, node: yaml.Node, key: str) -> Location:
    mark = node.start_mark
    return Location(file, mark.line + 1, mark.column + 1, key)


def _join(path: str, key: object) -> str:
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else str(key)


class _Builder:
    def __init__(self, file: str) -> None:
        self.file = file
        self.count = 0
        self._constructor = yaml.SafeLoader.__new__(yaml.SafeLoader)
        yaml.constructor.SafeConstructor.__init__(self._constructor)

    def build(self, node: yaml.Node, path: str) -> object:
        self.count += 1
        if self.count > MAX_NODES:
            raise InputError(
                f"the document has more than {MAX_NODES} values (an alias bomb?)",
                _loc(self.file, node, path),
            )
        if isinstance(node, yaml.MappingNode):
            return self._mapping(node, path)
        if isinstance(node, yaml.SequenceNode):
            if node.tag != "tag:yaml.org,2002:seq":
                raise InputError(f"the tag {node.tag!r} is not allowed: gait and profile files hold plain values "
                                 "only", _loc(self.file, node, path))
            out = Sequence()
            out.location = _loc(self.file, node, path)
            out.locations = []
            for i, item in enumerate(node.value):
                out.locations.append(_loc(self.file, item, _join(path, i)))
                out.append(self.build(item, _join(path, i)))
            return out
        return self._scalar(node, path)

    def _scalar(self, node: yaml.ScalarNode, path: str) -> object:
        if node.tag.startswith("tag:yaml.org,2002:python/") or not node.tag.startswith("tag:yaml.org,2002:"):
            raise InputError(
                f"the tag {node.tag!r} is not allowed: gait and profile files hold plain values only",
                _loc(self.file, node, path),
            )
        try:
            return self._constructor.construct_object(node, deep=True)
        except yaml.YAMLError as exc:
            raise InputError(f"cannot read this value: {exc}", _loc(self.file, node, path)) from None

    def _mapping(self, node: yaml.MappingNode, path: str) -> Mapping:
        if node.tag != "tag:yaml.org,2002:map":
            raise InputError(f"the tag {node.tag!r} is not allowed here", _loc(self.file, node, path))
        self._constructor.flatten_mapping(node)
        out = Mapping()
        out.location = _loc(self.file, node, path)
        out.locations = {}
        for key_node, value_node in node.value:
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
        return out


def load_yaml_text(text: str, file: str) -> object:
    """Parse one YAML document from ``text`` into Mapping/Sequence/scalars with locations."""
    if len(text.encode("utf-8", "replace")) > MAX_FILE_BYTES:
        raise InputError(f"the file is larger than {MAX_FILE_BYTES} bytes", Location(file))
    try:
        loader = yaml.SafeLoader(text)
        try:
            node = loader.get_single_node()
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = Location(file, mark.line + 1, mark.column + 1) if mark else Location(file)
        raise InputError(f"not valid YAML: {exc.problem or exc.context}", where) from None
    except yaml.YAMLError as exc:
        raise InputError(f"not valid YAML: {exc}", Location(file)) from None
    if node is None:
        raise InputError("the file is empty", Location(file))
    return _Builder(file).build(node, "")


def load_yaml_file(path: str | Path) -> object:
    """Read and parse a YAML file; a missing or unreadable file is an ``InputError``."""
    path = Path(path)
    try:
        if path.stat().st_size > MAX_FILE_BYTES:
            raise InputError(f"the file is larger than {MAX_FILE_BYTES} bytes", Location(str(path)))
        text = path.read_text(encoding="utf-8")
        note_input(path)  # no output of this run may replace it
    except FileNotFoundError:
        raise InputError("no such file", Location(str(path))) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the file: {exc}", Location(str(path))) from None
    return load_yaml_text(text, str(path))
