"""Where the built-in gait and profile files live, and resolving a name-or-path argument.

In a wheel they are shipped as ``gaitc/_builtin/{gaits,profiles}``; in a source checkout (or an
editable install) they are the top-level ``gaits/`` and ``profiles/`` folders.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Literal

from gaitc.errors import InputError, Location, did_you_mean

if TYPE_CHECKING:
    from pathlib import Path

# gaitc/ (this module is gaitc/files/builtin.py), as Path(__file__).resolve().parent.parent
_PACKAGE = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))


def _folder(kind: str) -> str:
    shipped = os.path.join(_PACKAGE, "_builtin", kind)
    if os.path.isdir(shipped):
        return shipped
    return os.path.join(os.path.dirname(_PACKAGE), kind)


def folder(kind: str) -> Path:
    """The folder of built-in ``gaits`` or ``profiles``."""
    from pathlib import Path

    return Path(_folder(kind))


def names(kind: str) -> list[str]:
    return sorted(p.stem for p in folder(kind).glob("*.yaml"))


# What pathlib's PurePosixPath makes of a path (str, name, suffix, stem), without importing pathlib
# (~4 ms of a check's start: it imports urllib.parse and ipaddress); elsewhere than POSIX, pathlib's.

def normal_path(spec: str) -> str:
    """``str(Path(spec))``: empty and ``.`` parts and trailing slashes dropped, ``//`` kept as a root."""
    if os.name != "posix":
        from pathlib import Path

        return str(Path(spec))
    root = "//" if spec.startswith("//") and not spec.startswith("///") else "/" if spec.startswith("/") else ""
    return root + "/".join(part for part in spec.split("/") if part and part != ".") or "."


def path_name(spec: str) -> str:
    """``Path(spec).name``: the last part ('' for a root or an empty path)."""
    if os.name != "posix":
        from pathlib import Path

        return Path(spec).name
    parts = [part for part in spec.split("/") if part and part != "."]
    return parts[-1] if parts else ""


def path_suffix(spec: str) -> str:
    """``Path(spec).suffix``: the name's last ``.ext`` ('' for none, a dot file, or a name ending in a dot)."""
    name = path_name(spec)
    i = name.rfind(".")
    return name[i:] if 0 < i < len(name) - 1 else ""


def path_stem(spec: str) -> str:
    """``Path(spec).stem``: the name without its suffix."""
    name, suffix = path_name(spec), path_suffix(spec)
    return name[: -len(suffix)] if suffix else name


def exists(path: str | Path) -> bool:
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
    return path_suffix(spec).lower() in (".json", ".csv")


def resolve(spec: str, kind: str) -> Path:
    """A path for ``spec``: an existing file, or the built-in of that name."""
    from pathlib import Path

    return Path(resolve_name(spec, kind))


def resolve_name(spec: str, kind: str) -> str:
    """``str(resolve(spec, kind))``, without pathlib (the check's path)."""
    path = normal_path(spec)
    if path_suffix(spec) in (".yaml", ".yml", ".json", ".csv") or exists(path) or "/" in spec:
        if not exists(path):
            raise InputError(f"no such file: {spec}")
        return path
    candidate = os.path.join(_folder(kind), f"{spec}.yaml")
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
