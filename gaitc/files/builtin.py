"""Where the built-in gait and profile files live, and resolving a name-or-path argument.

In a wheel they are shipped as ``gaitc/_builtin/{gaits,profiles}``; in a source checkout (or an
editable install) they are the top-level ``gaits/`` and ``profiles/`` folders.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Literal

from gaitc.errors import InputError, Location, did_you_mean

_PACKAGE = Path(__file__).resolve().parent.parent  # gaitc/ (this module is gaitc/files/builtin.py)


def folder(kind: str) -> Path:
    """The folder of built-in ``gaits`` or ``profiles``."""
    shipped = _PACKAGE / "_builtin" / kind
    if shipped.is_dir():
        return shipped
    return _PACKAGE.parent / kind


def names(kind: str) -> list[str]:
    return sorted(p.stem for p in folder(kind).glob("*.yaml"))


def exists(path: Path) -> bool:
    """Whether anything stands at ``path``; a name the system cannot look up (a NUL byte, too long, a
    symlink loop) is an ``InputError`` naming it."""
    where = Location(repr(str(path))[1:-1] if "\x00" in str(path) else str(path))
    try:
        os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        return False
    except ValueError:
        raise InputError("the file name contains a NUL character", where) from None
    except OSError as exc:
        raise InputError(f"cannot look up the file: {exc.strerror or exc}", where) from None
    return True


def is_sequence_file(spec: str) -> bool:
    """Whether ``spec`` names a compiled sequence (.json, .csv: ``gaitc.files.sequence_io``), not a gait."""
    return Path(spec).suffix.lower() in (".json", ".csv")


def resolve(spec: str, kind: str) -> Path:
    """A path for ``spec``: an existing file, or the built-in of that name."""
    path = Path(spec)
    if path.suffix in (".yaml", ".yml", ".json", ".csv") or exists(path) or "/" in spec:
        if not exists(path):
            raise InputError(f"no such file: {spec}")
        return path
    candidate = folder(kind) / f"{spec}.yaml"
    if exists(candidate):
        return candidate
    what = "gait" if kind == "gaits" else "profile"
    raise InputError(
        f"{spec!r} is neither a file nor a built-in {what}{did_you_mean(spec, names(kind))}; "
        f"built-in: {', '.join(names(kind))}"
    )


Category = Literal["gait", "profile"]

CATEGORIES: tuple[Category, ...] = ("gait", "profile")


def builtin_names(category: Category | None = None) -> list[str]:
    """The built-in gait and/or profile names, sorted."""
    kinds = CATEGORIES if category is None else (category,)
    return sorted({n for c in kinds for n in names(f"{c}s")})


def find_builtin(name: str, category: Category | None = None) -> tuple[Category, Path]:
    """(category, file) of the built-in gait or profile ``name``; an InputError naming the close
    matches otherwise, and when a gait and a profile share the name without ``category``."""
    kinds = CATEGORIES if category is None else (category,)
    found = [(c, folder(f"{c}s") / f"{name}.yaml") for c in kinds
             if name in names(f"{c}s")]
    if len(found) == 1:
        return found[0]
    if found:
        raise InputError(f"{name!r} is both a built-in gait and a built-in profile; say --type gait or "
                         "--type profile")
    what = "gait or profile" if category is None else category
    known = builtin_names(category)
    other = [c for c in CATEGORIES if c != category and name in names(f"{c}s")] if category else []
    also = f"; {name!r} is a built-in {other[0]} (--type {other[0]})" if other else ""
    raise InputError(f"no built-in {what} {name!r}{did_you_mean(name, known)}{also}; built-in: {', '.join(known)} "
                     "(gaitc list)")
