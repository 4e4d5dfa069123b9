"""Name -> plugin registries for gait kinds and targets, discovered lazily.

A registry knows its built-ins as names and module paths, so looking one up imports that one module
and nothing else (``gaitc check`` of a gait imports one kind and its controller's one target, not
all of them). Outside packages add entries through an entry-point group without touching gaitc;
the group is scanned (``importlib.metadata``, itself ~30 ms to import) only when a name is not built
in, or when every name is asked for.

A built-in module defines its entry as a module-level ``KIND`` or ``TARGET`` and imports neither this
module nor its package's face: the registry takes the attribute when it imports the module, so the
tables below name the built-ins without an import cycle (``tests/test_layering.py``). An outside
plug-in calls ``gaitc.kinds.register`` / ``gaitc.targets.register`` when its entry point loads it.
A target's line also says whether it is a file or a wire target, so the wire protocols ``stream``
and ``emulate`` offer are listed without importing a target: a new target is its module and its line.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from typing import Generic, TypeVar

from gaitc.errors import InputError, did_you_mean
from gaitc.types import Kind, Target

T = TypeVar("T")


class Registry(Generic[T]):
    """Plugins of one sort, found by name.

    builtin: name -> the module that defines it as its ``attribute`` (or registers it on import), or
             (module, kind) where the entry's ``kind`` attribute is known without importing it (a
             target's ``file`` or ``wire``); read live, so a test may add a line; checked by the tests
             against the modules.
    """

    def __init__(self, what: str, builtin: Mapping[str, str | tuple[str, str]], entry_point_group: str,
                 attribute: str = "") -> None:
        self.what = what
        self._builtin = builtin
        self._attribute = attribute
        self._group = entry_point_group
        self._items: dict[str, T] = {}
        self._loaded = False  # the entry-point group has been scanned
        self._scanning = False

    def _line(self, name: str) -> tuple[str, str | None] | None:
        """(module, kind or None) of the built-in ``name``, or None when it is not built in."""
        line = self._builtin.get(name)
        if line is None:
            return None
        return (line, None) if isinstance(line, str) else line

    def register(self, name: str, item: T) -> T:
        if self._scanning and name in self._builtin:
            raise ValueError(f"{self.what} {name!r} is built in; a plug-in cannot replace it")
        if name in self._items and self._items[name] is not item:
            raise ValueError(f"{self.what} {name!r} registered twice")
        self._items[name] = item
        return item

    def _builtin_item(self, name: str) -> T | None:
        line = self._line(name)
        if line is None:
            return None
        module, kind = line
        if name not in self._items:
            loaded = importlib.import_module(module)
            item = getattr(loaded, self._attribute, None) if self._attribute else None
            if item is not None and getattr(item, "name", None) == name and name not in self._items:
                self._items[name] = item
        if name not in self._items:  # the table and the module disagree: a bug in gaitc
            raise RuntimeError(f"module {module} did not register the built-in {self.what} {name!r}")
        found = getattr(self._items[name], "kind", None)
        if kind is not None and found != kind:
            raise RuntimeError(f"the built-in {self.what} {name!r} of {module} is a {found}, "
                               f"its line in gaitc.registry says {kind}")
        return self._items[name]

    def _scan(self) -> None:
        """Load every plugin of the entry-point group once; a broken one warns and is left out."""
        if self._loaded:
            return
        self._loaded = True
        from importlib.metadata import entry_points

        self._scanning = True
        try:
            for ep in entry_points(group=self._group):
                try:
                    ep.load()
                except Exception as exc:  # a broken plugin must not break the built-ins
                    import warnings

                    warnings.warn(f"{self.what} plugin {ep.name!r} failed to load: {exc}", stacklevel=3)
        finally:
            self._scanning = False

    def find(self, name: str) -> T | None:
        """The entry called ``name``, or None; the entry points are scanned only for a name not built in."""
        if name in self._items:
            return self._items[name]
        item = self._builtin_item(name)
        if item is None:
            self._scan()
            item = self._items.get(name)
        return item

    def get(self, name: str) -> T:
        """The entry called ``name``; an unknown name is an ``InputError`` with the close and known names."""
        item = self.find(name)
        if item is None:
            known = self.names()
            raise InputError(f"unknown {self.what} {name!r}{did_you_mean(name, known)}; known: {', '.join(known)}")
        return item

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and self.find(name) is not None

    def names(self, kind: str | None = None) -> list[str]:
        """Every name, sorted: the built-ins (without importing them) and the plugins; with ``kind``,
        only the entries of that kind (a built-in's kind is its table line's)."""
        self._scan()
        if kind is None:
            return sorted(set(self._builtin) | set(self._items))
        built = {name for name in self._builtin if (line := self._line(name)) is not None and line[1] == kind}
        plugins = {name for name, item in self._items.items()
                   if name not in self._builtin and getattr(item, "kind", None) == kind}
        return sorted(built | plugins)

    def __iter__(self) -> Iterator[tuple[str, T]]:
        """(name, entry) pairs sorted by name; this imports every built-in and plugin."""
        for name in self._builtin:
            self._builtin_item(name)
        self._scan()
        return iter(sorted(self._items.items()))


#: built-in kind name -> the module whose ``KIND`` it is (imported only when that name is used)
KIND_MODULES: dict[str, str] = {
    "traveling-wave": "gaitc.kinds.traveling_wave",
    "serpentine": "gaitc.kinds.serpentine",
    "sidewinding": "gaitc.kinds.sidewinding",
    "lateral-rolling": "gaitc.kinds.lateral_rolling",
}

#: built-in target name -> (the module whose ``TARGET`` it is, its kind: a ``file`` or a ``wire`` protocol);
#: a lookup imports that one module, a list of the wire protocols imports none
TARGET_TABLE: dict[str, tuple[str, str]] = {
    "csv": ("gaitc.targets.csv_file", "file"),
    "json": ("gaitc.targets.json_file", "file"),
    "maestro-script": ("gaitc.targets.maestro_script", "file"),
    "ssc32": ("gaitc.targets.ssc32", "wire"),
    "maestro": ("gaitc.targets.maestro", "wire"),
    "pololu": ("gaitc.targets.pololu", "wire"),
    "mini-ssc": ("gaitc.targets.mini_ssc", "wire"),
    "dynamixel2": ("gaitc.targets.dynamixel2", "wire"),
    "dynamixel1": ("gaitc.targets.dynamixel1", "wire"),
    "lx16a": ("gaitc.targets.lx16a", "wire"),
    "arduino": ("gaitc.targets.arduino", "file"),
    "ros2-trajectory": ("gaitc.targets.ros2_trajectory", "file"),
}

#: built-in target name -> its module (the table without the kinds)
TARGET_MODULES: dict[str, str] = {name: module for name, (module, _) in TARGET_TABLE.items()}

KINDS: Registry[Kind] = Registry("gait kind", KIND_MODULES, "gaitc.kinds", "KIND")
TARGETS: Registry[Target] = Registry("target", TARGET_TABLE, "gaitc.targets", "TARGET")
