"""Shared pytest configuration: the ``--regen-golden`` option and the ``golden`` fixture.

Golden files live in ``tests/golden/``. A test calls ``golden("name.txt", data)``: normally the data
must equal the stored file byte for byte; with ``pytest --regen-golden`` the file is (re)written
instead, to be reviewed in the diff before it is committed.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

GOLDEN_DIR = Path(__file__).parent / "golden"


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--regen-golden", action="store_true", default=False,
                     help="rewrite the golden files under tests/golden/ instead of comparing with them")


@pytest.fixture
def golden(request: pytest.FixtureRequest) -> Callable[[str, bytes], None]:
    """``golden(relative_name, data)``: compare ``data`` with ``tests/golden/<relative_name>``."""
    regen = request.config.getoption("--regen-golden")

    def check(name: str, data: bytes) -> None:
        path = GOLDEN_DIR / name
        if regen:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
            return
        if not path.exists():
            pytest.fail(f"golden file {path} is missing: run `pytest --regen-golden` and review the diff")
        expected = path.read_bytes()
        if data != expected:
            new = data.decode("ascii", "replace").splitlines()
            old = expected.decode("ascii", "replace").splitlines()
            first = next((i for i, (a, b) in enumerate(zip(new, old, strict=False)) if a != b), min(len(new), len(old)))
            got = new[first] if first < len(new) else "<end>"
            want = old[first] if first < len(old) else "<end>"
            pytest.fail(f"{name} differs from its golden file at line {first + 1}:\n  got:  {got}\n  want: {want}\n"
                        "(run `pytest --regen-golden` if the change is intended)")

    return check


@pytest.fixture(autouse=True)
def _no_user_defaults(monkeypatch: pytest.MonkeyPatch) -> None:
    """A developer's GAITC_PROFILE / GAITC_PORT (their everyday defaults) never reach a test."""
    for variable in ("GAITC_PROFILE", "GAITC_PORT"):
        monkeypatch.delenv(variable, raising=False)
