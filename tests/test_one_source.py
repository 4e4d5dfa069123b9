"""One of each thing in the CLI layer: one value formatter, each command's summary written once, the
wire protocols listed from the registry's table (issue 13 item 4)."""

from __future__ import annotations

import difflib
import importlib.metadata
import inspect
import math
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from gaitc import registry
from gaitc.cli import COMMANDS
from gaitc.emulate import controller
from gaitc.files.units import format_quantity
from gaitc.registry import Registry
from tests.helpers import run_cli

ROOT = Path(__file__).parents[1]


# one value formatter ---------------------------------------------------------------------------


@pytest.mark.parametrize(("value", "unit", "style", "digits", "shown"), [
    (math.pi / 6, "angle", "text", 4, "30 deg"),
    (math.pi / 6, "rad", "text", 4, "30 deg"),
    (math.pi, "angular_speed", "text", 4, "180 deg/s"),
    (math.pi, "rad/s^2", "text", 4, "180 deg/s^2"),
    (20.0, "angle", "text", 4, "1146 deg"),  # 20 rad = 1145.9 deg
    (0.02, "time", "text", 4, "0.02 s"),
    (1500.0, "pulse", "text", 4, "1500 us"),
    (math.pi, "number", "text", 6, "3.14159"),
    (2e6, "B/s", "text", 4, "2e+06 B/s"),
    (math.radians(12.34), "rad", "compact", 4, "12.3°"),
    (math.radians(150.4), "rad/s", "compact", 4, "150°/s"),
    (0.0331, "m", "compact", 4, "33.1 mm"),
    (1.23456, "N m", "compact", 4, "1.235 N m"),
    (0.123456, "", "compact", 4, "0.1235"),
    (0.15749, "%", "compact", 4, "15.7 %"),
    (0.25, "%", "text", 4, "25 %"),
    (0.1, "Hz", "text", 9, "0.1 Hz"),
])
def test_format_quantity_shows_si_values_as_people_read_them(value, unit, style, digits, shown):
    assert format_quantity(value, unit, style=style, digits=digits) == shown


@pytest.mark.parametrize("value", [None, math.nan, math.inf])
def test_a_missing_value_is_a_dash_in_either_style(value):
    assert format_quantity(value, "rad") == "-"
    assert format_quantity(value, "m", style="compact") == "-"


def test_no_other_module_defines_its_own_value_formatter():
    """The check renderer's SI formatter was a second copy of units.format_quantity (duplicates D50)."""
    from gaitc.cli import check_render

    assert not hasattr(check_render, "format_value")
    assert "format_quantity" in inspect.getsource(check_render)


# each command's summary written once ------------------------------------------------------------


def _words(text: str) -> str:
    return " ".join(text.split())


def _first_paragraph(text: str) -> str:
    return _words(inspect.cleandoc(text).split("\n\n")[0])


@pytest.mark.parametrize("name", list(COMMANDS))
def test_a_command_help_opens_with_its_summary_from_the_table(name):
    code, out, _ = run_cli([name, "--help"])
    assert code == 0
    opening = _words(out.split("\n\n")[1])  # after the Usage line
    assert opening == COMMANDS[name].summary


def test_the_group_help_lists_each_summary():
    code, out, _ = run_cli(["--help"])
    assert code == 0
    listing = _words(out.split("Commands:")[1])
    for name, entry in COMMANDS.items():
        assert f"{name} {entry.summary}" in listing


@pytest.mark.parametrize("name", list(COMMANDS))
def test_a_command_docstring_does_not_repeat_its_summary(name):
    """The summary lives in COMMANDS only: the module's docstring holds the rest of the help."""
    module = __import__(COMMANDS[name].module, fromlist=["command"])
    doc = module.command.callback.__doc__ or ""
    summary = COMMANDS[name].summary
    opening = _first_paragraph(doc)
    similarity = difflib.SequenceMatcher(None, summary.lower(), opening.lower()).ratio()
    assert similarity < 0.6, f"{name}: the docstring opens with its summary again: {opening!r}"
    sources = [p for p in (ROOT / "gaitc" / "cli").glob("*.py")
               if summary in _words(p.read_text(encoding="utf-8"))]
    assert [p.name for p in sources] == ["__init__.py"]


# the wire protocols come from the registry ------------------------------------------------------


THROWAWAY = "throwaway-wire"


@pytest.fixture
def throwaway_target(monkeypatch):
    """A wire target that exists only as a line of the registry's table (its module is never imported)."""
    monkeypatch.setitem(registry.TARGET_TABLE, THROWAWAY, ("tests._no_such_target_module", "wire"))
    return THROWAWAY


def test_a_target_line_in_the_registry_is_offered_by_stream(throwaway_target):
    code, out, _ = run_cli(["stream", "--help"])
    assert code == 0
    assert throwaway_target in _words(out.split("--protocol")[1].split("--baud")[0])
    assert throwaway_target in registry.TARGETS.names(kind="wire")
    assert throwaway_target not in registry.TARGETS.names(kind="file")


def test_emulate_offers_the_registry_protocols_it_has_a_decoder_for(throwaway_target, monkeypatch):
    def protocol_help() -> str:
        code, out, _ = run_cli(["emulate", "--help"])
        assert code == 0
        return _words(out.split("--protocol P")[1].split("--profile")[0])

    assert throwaway_target not in protocol_help()  # a wire target without a decoder is not emulated
    for name in controller.PROTOCOLS:
        assert name in protocol_help()
    monkeypatch.setattr(controller, "PROTOCOLS", (*controller.PROTOCOLS, throwaway_target))
    assert throwaway_target in protocol_help()
    code, _, err = run_cli(["emulate", "--protocol", "csv"])
    assert code == 2 and "'csv' is not one of" in err and throwaway_target in err


def test_streaming_a_file_target_names_the_registry_wire_protocols(throwaway_target):
    from gaitc.errors import InputError
    from gaitc.files.profile import load_profile
    from gaitc.stream.session import stream_profile, wire_target

    profile = stream_profile(load_profile("chen2007-sim16"), protocol="csv")
    with pytest.raises(InputError, match=rf"'csv' is a file target; streaming needs a wire protocol: .*{THROWAWAY}"):
        wire_target(profile)


def test_a_table_kind_that_disagrees_with_the_module_is_a_bug():
    reg = Registry("target", {"csv": ("gaitc.targets.csv_file", "wire")}, "test.none", "TARGET")
    with pytest.raises(RuntimeError, match=r"is a file, its line in gaitc\.registry says wire"):
        reg.get("csv")


def test_listing_the_wire_protocols_imports_no_target():
    code = ("import sys\nfrom gaitc.cli import main\n"
            "try:\n    main(['stream', '--help'])\nexcept SystemExit:\n    pass\n"
            "print('MODULES', ' '.join(sorted(sys.modules)))\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    modules = proc.stdout.rpartition("MODULES ")[2].split()
    assert "maestro" in proc.stdout  # the help named the protocols
    targets = [m for m in modules if re.fullmatch(r"gaitc\.targets\.\w+", m)]
    assert targets == [], targets


@dataclass(frozen=True)
class _Item:
    name: str
    kind: str


HOLDER: list = []  # the registry the plug-in module below registers into
PLUGIN = ("import tests.test_one_source as t\n"
          "t.HOLDER[0].register('gamma', t._Item('gamma', 'wire'))\n"
          "t.HOLDER[0].register('delta', t._Item('delta', 'file'))\n")


def test_a_plugin_wire_target_is_listed_with_the_built_in_ones(tmp_path, monkeypatch):
    (tmp_path / "_wire_plugin.py").write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "_wire_plugin", raising=False)
    ep = importlib.metadata.EntryPoint("gamma", "_wire_plugin", "test.wire")
    monkeypatch.setattr(importlib.metadata, "entry_points",
                        lambda **kw: [ep] if kw.get("group") == "test.wire" else [])
    reg: Registry[_Item] = Registry("target", {"alpha": ("_never_imported_a", "wire"),
                                               "beta": ("_never_imported_b", "file")}, "test.wire", "TARGET")
    monkeypatch.setattr(sys.modules[__name__], "HOLDER", [reg])
    assert reg.names(kind="wire") == ["alpha", "gamma"]
    assert reg.names(kind="file") == ["beta", "delta"]
    assert "_never_imported_a" not in sys.modules and "_never_imported_b" not in sys.modules
