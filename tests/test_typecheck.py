"""The type checker runs clean over gaitc/ (``[tool.mypy]`` in pyproject.toml), so it is part of
the test command: an annotation that lies, an Optional used unchecked or a stale ``type: ignore``
fails here."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _mypy(*args: str) -> subprocess.CompletedProcess:
    try:
        import mypy  # noqa: F401  (the test extra installs it)
    except ImportError:  # pragma: no cover - a broken environment, not a reason to skip
        raise AssertionError("mypy is not installed: pip install -e '.[test]'") from None
    return subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"), *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=900)


def test_mypy_is_clean_over_gaitc() -> None:
    done = _mypy()
    assert done.returncode == 0, f"mypy (config in pyproject.toml) found:\n{done.stdout}{done.stderr}"


def test_the_config_catches_an_unchecked_optional_in_an_untyped_function(tmp_path: Path) -> None:
    # what the settings are for: bodies of unannotated functions are checked, None is not silently
    # any type, an implicit Optional default is refused, an unused ignore is reported
    bad = tmp_path / "bad.py"
    bad.write_text(
        "def first(xs: list[int] | None) -> int:\n"
        "    return xs[0]\n"
        "def untyped(s):\n"
        "    n: int = 'x'\n"
        "    return n\n"
        "def implicit(x: int = None) -> int:\n"
        "    return 1\n"
        "y = 1  # type: ignore[assignment]\n"
    )
    done = _mypy("--no-incremental", str(bad))
    out = done.stdout
    assert done.returncode == 1, out
    assert "bad.py:2:" in out and "[index]" in out, out
    assert "bad.py:4:" in out and "[assignment]" in out, out
    assert "bad.py:6:" in out, out
    assert "bad.py:8:" in out and "unused-ignore" in out, out
