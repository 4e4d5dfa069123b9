"""Figures of a gait: joint angles with the servo ranges, joint torques with the servo limits, body
shapes at chosen times, an animation of the body moving, and sweep results.

In: a ``Trajectory`` and its ``Profile``, the estimator's torques or a sweep's rows; out: figure
files (PNG, SVG, PDF, GIF).

matplotlib (and Pillow for GIFs) is an optional extra, ``pip install 'gaitc[plot]'``. It is
imported only here, on first use, with the Agg backend (no display needed); without it every
function raises an ``InputError`` that says how to install it (exit code 2).
"""

from __future__ import annotations

from typing import Any

from gaitc.errors import InputError

INSTALL_HINT = "pip install 'gaitc[plot]'"
KINDS = ("angles", "torques", "shape")


def require_matplotlib() -> Any:
    """The ``matplotlib`` module, switched to the Agg backend; a clear error when it is missing."""
    try:
        import matplotlib
    except ImportError:
        raise InputError(f"plotting needs matplotlib, which is not installed: {INSTALL_HINT}") from None
    matplotlib.use("Agg", force=True)
    return matplotlib


def require_pillow() -> None:
    """Pillow, for GIF animations; a clear error when it is missing."""
    try:
        import PIL  # noqa: F401
    except ImportError:
        raise InputError(f"--animate writes GIFs with Pillow, which is not installed: {INSTALL_HINT}") from None


def save_figure(fig: Any, path: str, dpi: float) -> None:
    """Render ``fig`` to ``path`` (format from the suffix) and write the file atomically."""
    import io
    from pathlib import Path

    from gaitc.files.fileio import write_atomic

    suffix = Path(path).suffix.lower().lstrip(".")
    formats = ("png", "svg", "pdf")
    if suffix not in formats:
        raise InputError(f"cannot write a figure as {path!r}: use a .png, .svg or .pdf file "
                         "(.gif with --animate)")
    buf = io.BytesIO()
    fig.savefig(buf, format=suffix, dpi=dpi)
    write_atomic(path, buf.getvalue())


__all__ = ["INSTALL_HINT", "KINDS", "require_matplotlib", "require_pillow", "save_figure"]
