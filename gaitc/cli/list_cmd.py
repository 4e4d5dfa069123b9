"""``gaitc list``: the gaits, profiles, targets and gait kinds gaitc knows, each with where it comes from.

Gaits and profiles are files shipped in the package (the folder is named in the table's title;
``gaitc show``/``gaitc init`` print or copy one); targets and kinds are modules, built in or added by
another package through an entry point (its name and distribution are shown).
"""

from __future__ import annotations

import click


def _gait_rows() -> list[list[str]]:
    from gaitc.errors import InputError
    from gaitc.files import builtin
    from gaitc.gait.plan import load_gait

    rows = []
    for name in builtin.names("gaits"):
        try:
            doc = load_gait(name).doc
        except InputError as exc:
            rows.append([name, "?", "?", f"unreadable: {exc}"])
            continue
        kind = "sequence" if "sequence" in doc else str(doc.get("kind", "?"))
        text = str(doc.get("description", ""))
        if doc.get("counter_example"):
            text = f"COUNTER-EXAMPLE (check refuses it): {text}"
        rows.append([name, kind, str(doc.get("profile", "")), text])
    return rows


def _profile_rows() -> list[list[str]]:
    from gaitc.files import builtin
    from gaitc.files.profile import load_profile

    rows = []
    for name in builtin.names("profiles"):
        p = load_profile(name)
        axes = "/".join(sorted({j.axis for j in p.joints}))
        rows.append([name, str(len(p.joints)), axes, f"{p.controller.protocol} @ {p.controller.baud}",
                     p.description])
    return rows


def _target_rows() -> list[list[str]]:
    from gaitc.targets import TARGETS

    return [[name, t.kind, t.unit, origin(t.render, "gaitc.targets"), t.description]
            for name, t in TARGETS]


def _kind_rows() -> list[list[str]]:
    from gaitc.kinds import KINDS

    return [[name, "/".join(k.planes), ", ".join(sorted(k.presets)) or "-", origin(k.angles, "gaitc.kinds"),
             k.description] for name, k in KINDS]


def origin(func: object, group: str) -> str:
    """Where a registered target or kind comes from: ``built-in`` (defined in gaitc), ``plug-in NAME
    (DIST VERSION)`` for an entry point of ``group`` whose package defines ``func``, else its module."""
    from functools import partial

    while isinstance(func, partial):  # a partial's own module is functools: look at what it wraps
        func = func.func
    module = getattr(func, "__module__", None) or "?"
    if module == "gaitc" or module.startswith("gaitc."):
        return "built-in"
    from importlib.metadata import entry_points

    for ep in entry_points(group=group):
        package = ep.module.split(".")[0]
        if module == ep.module or module.split(".")[0] == package:
            dist = getattr(ep, "dist", None)
            where = f" ({dist.name} {dist.version})" if dist is not None else ""
            return f"plug-in {ep.name}{where}"
    return f"module {module}"


def _folder(kind: str) -> str:
    from gaitc.files import builtin

    return str(builtin.folder(kind))


WHAT = ["gaits", "profiles", "targets", "kinds"]


@click.command(name="list")
@click.argument("what", required=False, type=click.Choice(WHAT))
def command(what: str | None) -> None:
    """Each with where it comes from. Gaits and profiles are built in (the folder is in the title: `gaitc
    show NAME` prints one, `gaitc init NAME` copies it to edit); targets and kinds are built in or come
    from a plug-in's entry point.
    """
    from gaitc.cli.tables import print_table

    if what in (None, "gaits"):
        print_table(f"gaits (built-in, {_folder('gaits')})", ["name", "kind", "profile", "description"],
                    _gait_rows())
    if what in (None, "profiles"):
        print_table(f"profiles (built-in, {_folder('profiles')})",
                    ["name", "joints", "axes", "controller", "description"], _profile_rows())
    if what in (None, "targets"):
        print_table("targets", ["name", "kind", "unit", "from", "description"], _target_rows())
    if what in (None, "kinds"):
        print_table("gait kinds", ["name", "planes", "presets", "from", "description"], _kind_rows())
