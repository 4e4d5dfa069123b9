"""Gait kinds: one module each, registered by the name a gait file's ``kind:`` uses.

A kind turns one resolved segment and the robot into joint angles: ``angles(segment, profile, s)``
with ``s`` the curve parameter (T,) m, returning (T, J) rad. A built-in kind has its line in ``BUILTIN``
(name -> module: a lookup imports that module alone; a test holds the table to the modules); outside
packages add kinds through the ``gaitc.kinds`` entry-point group.
"""

from __future__ import annotations

from gaitc.registry import Registry
from gaitc.types import Kind

__all__ = ["BUILTIN", "KINDS", "Kind", "register"]  # Kind and register: the names an outside plug-in imports


#: built-in kind name -> the module that registers it (imported only when that name is used)
BUILTIN: dict[str, str] = {
    "traveling-wave": "gaitc.kinds.traveling_wave",
    "serpentine": "gaitc.kinds.serpentine",
    "sidewinding": "gaitc.kinds.sidewinding",
    "lateral-rolling": "gaitc.kinds.lateral_rolling",
}
BUILTIN_MODULES: tuple[str, ...] = tuple(BUILTIN.values())

KINDS: Registry[Kind] = Registry("gait kind", BUILTIN, "gaitc.kinds")


def register(kind: Kind) -> Kind:
    """Add a kind to the registry; called by each kind module on import."""
    return KINDS.register(kind.name, kind)
