"""Change values in a YAML document's text, keeping its comments, order and layout.

``rewrite(text, target)`` turns the document in ``text`` into the plain data ``target`` by the
smallest text edits it can find: a changed scalar is replaced where it stands, a new key is added
to its mapping (a line in a block mapping, ``, key: value`` in a flow mapping), a removed key's
line goes. The result is parsed again and compared with ``target``; when the edits cannot express
the change, the whole document is dumped instead (comments lost, every key kept).
"""

from __future__ import annotations

from typing import Any

import yaml


def _plain(x: Any) -> Any:
    """Mapping/Sequence (with locations) as plain dicts and lists."""
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_plain(v) for v in x]
    return x


def scalar_text(value: Any) -> str:
    """A YAML value on one line: a plain scalar, or a flow mapping / list."""
    text = yaml.safe_dump(_plain(value), default_flow_style=True, sort_keys=False, width=10_000).strip()
    if text.endswith("\n..."):
        text = text[: -len("\n...")]
    if text.endswith("..."):
        text = text[:-3].rstrip()
    return text


Edit = tuple[int, int, str]  # replace text[start:end] with the string


def _line_end(text: str, index: int) -> int:
    """Index just past the newline of the line holding ``index`` (or the end of the text)."""
    nl = text.find("\n", index)
    return len(text) if nl < 0 else nl + 1


def _line_start(text: str, index: int) -> int:
    return text.rfind("\n", 0, index) + 1


def _value_end(text: str, node: yaml.Node) -> int:
    """Where the text of ``node`` ends (block nodes may end at the start of a later line)."""
    end = node.end_mark.index
    while end > node.start_mark.index and text[end - 1] in " \n\t":
        end -= 1
    return end


def _set(text: str, mapping: yaml.MappingNode, key: str, value: Any, edits: list[Edit]) -> None:
    """Edits that give ``key`` the value ``value`` in ``mapping``."""
    for key_node, value_node in mapping.value:
        if key_node.value == key:
            if isinstance(value_node, yaml.ScalarNode) or value_node.flow_style:
                edits.append((value_node.start_mark.index, _value_end(text, value_node), scalar_text(value)))
            else:  # a block mapping or list becomes a one-line value after the key
                edits.append((key_node.end_mark.index, _value_end(text, value_node), f": {scalar_text(value)}"))
            return
    entry = f"{key}: {scalar_text(value)}"
    if mapping.flow_style:
        close = mapping.end_mark.index - 1  # the '}'
        sep = ", " if mapping.value else ""
        edits.append((close, close, f"{sep}{entry}"))
        return
    if not mapping.value:
        raise ValueError("an empty block mapping")
    last = mapping.value[-1][1]
    at = _line_end(text, _value_end(text, last) - 1)
    indent = " " * mapping.value[0][0].start_mark.column
    prefix = "" if at == 0 or text[at - 1] == "\n" else "\n"
    edits.append((at, at, f"{prefix}{indent}{entry}\n"))


def _delete(text: str, mapping: yaml.MappingNode, key: str, edits: list[Edit]) -> None:
    for i, (key_node, value_node) in enumerate(mapping.value):
        if key_node.value != key:
            continue
        start, end = key_node.start_mark.index, _value_end(text, value_node)
        if mapping.flow_style:
            if i + 1 < len(mapping.value):  # up to the next key
                end = mapping.value[i + 1][0].start_mark.index
            elif i > 0:  # from the end of the previous value
                start = _value_end(text, mapping.value[i - 1][1])
            edits.append((start, end, ""))
        else:
            edits.append((_line_start(text, start), _line_end(text, end - 1), ""))
        return


def _diff(text: str, node: yaml.Node | None, old: Any, new: Any, edits: list[Edit]) -> None:
    if isinstance(node, yaml.MappingNode) and isinstance(old, dict) and isinstance(new, dict):
        children = {k.value: v for k, v in node.value}
        for key in old:
            if key not in new:
                _delete(text, node, key, edits)
        for key, value in new.items():
            if key not in old:
                _set(text, node, key, value, edits)
            elif old[key] != value:
                child = children[key]
                if isinstance(child, (yaml.MappingNode, yaml.SequenceNode)) and type(old[key]) is type(value) \
                        and isinstance(value, (dict, list)) and (not isinstance(value, list)
                                                                   or len(value) == len(old[key])):
                    _diff(text, child, old[key], value, edits)
                else:
                    _set(text, node, key, value, edits)
        return
    if isinstance(node, yaml.SequenceNode) and isinstance(old, list) and isinstance(new, list) \
            and len(old) == len(new):
        for item_node, a, b in zip(node.value, old, new, strict=True):
            if a == b:
                continue
            if isinstance(item_node, yaml.MappingNode) and isinstance(a, dict) and isinstance(b, dict):
                _diff(text, item_node, a, b, edits)
            else:
                edits.append((item_node.start_mark.index, _value_end(text, item_node), scalar_text(b)))
        return
    raise ValueError("the change is not expressible as an edit")


def _apply(text: str, edits: list[Edit]) -> str:
    """Apply edits from the end of the text backwards. Insertions at one place keep the order
    they were made in (an inner mapping's new key before the outer mapping's)."""
    order = sorted(range(len(edits)), key=lambda i: (edits[i][0], edits[i][1], i), reverse=True)
    limit = len(text) + 1
    for start, end, new in (edits[i] for i in order):
        if end > limit:
            raise ValueError("overlapping edits")
        text = text[:start] + new + text[end:]
        limit = start
    return text


def rewrite(text: str, target: Any, header: str = "") -> str:
    """The text of ``target`` (plain data), made from ``text`` by local edits where possible.

    header: comment lines put at the top (each without its '#').
    """
    target = _plain(target)
    out = None
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        old = yaml.safe_load(text)
        edits: list[Edit] = []
        _diff(text, node, old, target, edits)
        candidate = _apply(text, edits)
        if yaml.safe_load(candidate) == target:
            out = candidate
    except (yaml.YAMLError, ValueError, AttributeError, KeyError, TypeError):
        out = None
    if out is None:
        out = yaml.safe_dump(target, sort_keys=False, allow_unicode=True, width=100)
    if header:
        out = "".join(f"# {line}\n" for line in header.splitlines()) + out
    return out
