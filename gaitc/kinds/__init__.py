"""Gait kinds: one module each, registered by the name a gait file's ``kind:`` uses.

In: one resolved ``Segment``, the ``Profile`` and ``s``, the curve parameter (T,) m; out: the joint
angles (T, J) rad, from ``angles(segment, profile, s)``. A built-in kind is one module here that
defines ``KIND = Kind(...)`` and has its line in the name table of ``gaitc.registry`` (a lookup imports
that module alone; a test holds the table to the modules); it imports neither this package's face nor
the registry. Outside packages add kinds through the ``gaitc.kinds`` entry-point group (their module
calls ``register``). A kind never imports a target.
"""

from __future__ import annotations

from gaitc.registry import KIND_MODULES as BUILTIN
from gaitc.registry import KINDS
from gaitc.types import Kind

__all__ = ["BUILTIN", "KINDS", "Kind", "register"]  # Kind and register: the names an outside plug-in imports

BUILTIN_MODULES: tuple[str, ...] = tuple(BUILTIN.values())


def register(kind: Kind) -> Kind:
    """Add an outside plug-in's kind to the registry (its module calls this when its entry point loads it)."""
    return KINDS.register(kind.name, kind)
