"""Everyday use: show/init the built-ins, where list's entries come from, shell completion, and the
GAITC_PROFILE / GAITC_PORT defaults with check --json's sources."""

from __future__ import annotations

import functools
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from click.shell_completion import ShellComplete

from gaitc.cli import cli
from gaitc.cli.completion_cmd import COMPLETE_VAR
from gaitc.cli.list_cmd import origin
from gaitc.files import builtin, fileio
from tests.helpers import run_cli

ROOT = Path(__file__).parents[1]
GAITS = sorted(p.stem for p in (ROOT / "gaits").glob("*.yaml"))
PROFILES = sorted(p.stem for p in (ROOT / "profiles").glob("*.yaml"))


def _short_gait(tmp_path: Path, name: str = "flapping") -> Path:
    doc = yaml.safe_load((ROOT / "gaits" / f"{name}.yaml").read_text())
    doc["motion"] = {"frequency": "0.3 Hz", "duration": "1 s", "ramp": "0.2 s"}
    doc.pop("profile", None)
    path = tmp_path / "short.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


# gaitc show
@pytest.mark.parametrize(("name", "kind"), [("serpentine", "gait"), ("chen2007-spatial", "profile")])
def test_show_prints_the_file_and_its_path(name: str, kind: str) -> None:
    code, out, _ = run_cli(["show", name])
    assert code == 0
    first, rest = out.split("\n", 1)
    assert first.startswith(f"# built-in {kind} {name}: ")
    path = Path(first.split(": ", 1)[1])
    assert path.resolve() == (ROOT / f"{kind}s" / f"{name}.yaml").resolve()
    assert rest == path.read_text()
    assert yaml.safe_load(out) == yaml.safe_load(path.read_text())  # the comment leaves a valid file


def test_show_an_unknown_name_is_exit_2_with_did_you_mean() -> None:
    code, out, err = run_cli(["show", "serpentin"])
    assert code == 2 and out == ""
    assert "no built-in gait or profile 'serpentin' (did you mean 'serpentine'?)" in err
    code, _, err = run_cli(["show", "--type", "gait", "chen2007-spatial"])
    assert code == 2 and "'chen2007-spatial' is a built-in profile (--type profile)" in err


# gaitc init
def test_init_copies_the_builtin_and_never_overwrites(tmp_path: Path) -> None:
    code, out, _ = run_cli(["init", "serpentine", str(tmp_path)])
    assert code == 0
    copy = tmp_path / "serpentine.yaml"
    assert copy.read_bytes() == (ROOT / "gaits" / "serpentine.yaml").read_bytes()
    assert f"wrote {copy}" in out
    copy.write_text("# my edits\n")
    code, _, err = run_cli(["init", "serpentine", str(tmp_path)])
    assert code == 2
    assert err.strip() == f"gaitc: error: cannot write {copy}: it already exists (not overwritten)"
    assert copy.read_text() == "# my edits\n"
    assert [p.name for p in tmp_path.iterdir()] == ["serpentine.yaml"]  # no temporary left


def test_init_a_profile_to_a_file_name_then_use_it(tmp_path: Path) -> None:
    target = tmp_path / "robot.yaml"
    code, _, _ = run_cli(["init", "chen2007-spatial", str(target)])
    assert code == 0 and target.read_bytes() == (ROOT / "profiles" / "chen2007-spatial.yaml").read_bytes()
    code, out, err = run_cli(["check", str(_short_gait(tmp_path)), "--profile", str(target), "--json"])
    assert code == 0, err
    assert json.loads(out)["settings"]["profile"] == "chen2007-spatial"


def test_init_into_a_missing_folder_names_the_path(tmp_path: Path) -> None:
    code, _, err = run_cli(["init", "flapping", str(tmp_path / "nope")])
    assert code == 2
    assert f"cannot write {tmp_path / 'nope' / 'flapping.yaml'}: the folder {tmp_path / 'nope'} does not exist" in err


def test_a_file_that_appears_during_an_exclusive_write_is_kept(tmp_path: Path, monkeypatch) -> None:
    """No check-then-write race: the finished temporary is linked, which fails on whatever appeared."""
    path = tmp_path / "g.yaml"
    real_link = os.link

    def appears_first(src, dst, **kw):
        Path(dst).write_text("theirs")
        return real_link(src, dst, **kw)

    monkeypatch.setattr(os, "link", appears_first)
    with pytest.raises(fileio.InputError, match="already exists"):
        fileio.write_atomic(path, b"mine", overwrite=False)
    assert path.read_text() == "theirs" and [p.name for p in tmp_path.iterdir()] == ["g.yaml"]


def test_an_exclusive_write_refuses_a_dangling_symlink(tmp_path: Path) -> None:
    link = tmp_path / "g.yaml"
    link.symlink_to(tmp_path / "elsewhere.yaml")
    with pytest.raises(fileio.InputError, match="already exists"):
        fileio.write_atomic(link, b"x", overwrite=False)
    assert link.is_symlink() and not (tmp_path / "elsewhere.yaml").exists()


# gaitc list: where each comes from
def test_list_names_the_builtin_folders_and_each_origin() -> None:
    code, out, _ = run_cli(["list"])
    assert code == 0
    titles = [line for line in out.splitlines() if line.startswith("# ")]
    assert titles[0] == f"# gaits (built-in, {builtin.folder('gaits')})"
    assert titles[1] == f"# profiles (built-in, {builtin.folder('profiles')})"
    for section in ("targets", "gait kinds"):
        block = out.split(f"# {section}\n", 1)[1].split("\n# ", 1)[0].splitlines()
        head = block[0].split("\t")
        assert head[head.index("from")] == "from"
        assert {row.split("\t")[head.index("from")] for row in block[1:]} == {"built-in"}


def test_origin_of_a_plug_in_names_its_entry_point(monkeypatch) -> None:
    from importlib import metadata

    def render():  # stands for a plug-in's function
        return b""

    render.__module__ = "snakeplug._frames"  # a helper module of the plug-in's package
    ep = metadata.EntryPoint(name="snake-bus", value="snakeplug.targets", group="gaitc.targets")
    monkeypatch.setattr(metadata, "entry_points", lambda group: [ep] if group == "gaitc.targets" else [])
    assert origin(render, "gaitc.targets") == "plug-in snake-bus"
    assert origin(render, "gaitc.kinds") == "module snakeplug._frames"  # not that group's entry point
    assert origin(functools.partial(render), "gaitc.targets") == "plug-in snake-bus"  # not "module functools"
    render.__module__ = "gaitc.targets._wire"
    assert origin(render, "gaitc.targets") == "built-in"


# completion
def _complete(args: list[str], incomplete: str) -> list[tuple[str, str]]:
    items = ShellComplete(cli, {}, "gaitc", COMPLETE_VAR).get_completions(args, incomplete)
    return [(i.type, i.value) for i in items]


def _plain(args: list[str], incomplete: str) -> list[str]:
    return [v for t, v in _complete(args, incomplete) if t == "plain"]


def test_completion_of_gaits_profiles_and_names() -> None:
    assert _plain(["check"], "") == GAITS
    assert ("file", "ser") in _complete(["check"], "ser") and _plain(["check"], "ser") == ["serpentine"]
    assert _plain(["compile", "flapping", "--profile"], "chen2007-p") == ["chen2007-planar", "chen2007-planar-wheels"]
    assert _plain(["sweep"], "fl") == ["flapping"] and _plain(["tune"], "fl") == ["flapping"]
    assert _plain(["export-urdf"], "") == PROFILES
    assert _plain(["show"], "") == sorted(GAITS + PROFILES)
    assert _plain(["init", "--type", "profile"], "") == PROFILES


def test_completion_of_targets_protocols_ports_and_commands() -> None:
    from gaitc.targets import TARGETS

    assert _plain(["check", "flapping", "--target"], "") == TARGETS.names()
    assert "ros2-trajectory" in _plain(["compile", "flapping", "-t"], "ros")
    wire = sorted(n for n, t in TARGETS if t.kind == "wire")
    assert _plain(["stream", "flapping", "--protocol"], "") == wire
    assert {"maestro", "mini-ssc", "dynamixel2"} <= set(wire)
    ports = _complete(["stream", "flapping", "--port"], "")
    assert ports[0] == ("file", "") and ("plain", "loop://") in ports
    assert _plain([], "ex") == ["export-urdf"]
    assert {"show", "init", "completion"} <= set(_plain([], ""))
    assert "--friction-model" in _plain(["check", "flapping"], "--fr")
    assert _plain(["list"], "k") == ["kinds"] and _plain(["completion"], "") == ["bash", "zsh", "fish"]


def test_the_completion_protocol_through_the_entry_point(tmp_path: Path) -> None:
    """What the shell script runs: ``_GAITC_COMPLETE=bash_complete gaitc`` with COMP_WORDS."""
    env = {**os.environ, COMPLETE_VAR: "bash_complete", "COMP_WORDS": "gaitc check x --profile chen2007-s",
           "COMP_CWORD": "4"}
    out = subprocess.run([sys.executable, "-m", "gaitc"], env=env, cwd=tmp_path, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == ["file,chen2007-s", "plain,chen2007-sim16", "plain,chen2007-spatial"]


@pytest.mark.parametrize("shell", ["bash", "zsh", "fish"])
def test_completion_prints_the_script(shell: str) -> None:
    code, out, _ = run_cli(["completion", shell])
    assert code == 0
    assert "_GAITC_COMPLETE" in out and f"{shell}_complete" in out


def test_the_bash_script_completes_in_bash(tmp_path: Path) -> None:
    bash = shutil.which("bash")
    assert bash is not None  # the CI machine runs bash
    gaitc = tmp_path / "gaitc"
    gaitc.write_text(f"#!/bin/sh\nexec {sys.executable} -m gaitc \"$@\"\n")
    gaitc.chmod(0o755)
    script = run_cli(["completion", "bash"])[1]
    line = ('COMP_WORDS=(gaitc check ser); COMP_CWORD=2; _gaitc_completion gaitc 2>/dev/null; '
            'printf "%s\\n" "${COMPREPLY[@]}"')
    env = {**os.environ, "PATH": f"{tmp_path}:{os.environ['PATH']}"}
    out = subprocess.run([bash, "--norc", "-c", f"{script}\n{line}"], env=env, cwd=tmp_path, capture_output=True,
                         text=True, timeout=120)
    assert out.stdout.split() == ["serpentine"], out.stderr


# GAITC_PROFILE, GAITC_PORT and where each value came from
def test_gaitc_profile_is_the_default_and_the_option_wins(tmp_path: Path, monkeypatch) -> None:
    gait = str(_short_gait(tmp_path))
    monkeypatch.setenv("GAITC_PROFILE", "chen2007-sim16")
    code, out, err = run_cli(["check", gait, "--json"])
    assert code in (0, 1), err
    doc = json.loads(out)
    assert doc["settings"]["profile"] == "chen2007-sim16"
    assert doc["settings"]["sources"]["profile"] == "environment"
    code, out, _ = run_cli(["check", gait])
    assert out.splitlines()[0].startswith("flapping on chen2007-sim16 ($GAITC_PROFILE): ")  # so says the title
    code, out, _ = run_cli(["check", gait, "--json", "--profile", "chen2007-spatial", "--rate", "25Hz",
                            "--set", "friction=0.5"])
    doc = json.loads(out)
    assert doc["settings"]["profile"] == "chen2007-spatial" and doc["settings"]["friction"] == 0.5
    sources = doc["settings"]["sources"]
    assert sources["profile"] == "option" and sources["rate"] == "option" and sources["friction"] == "option"
    assert sources["window"] == "default" and sources["engine"] == "default"


def test_sources_without_options_or_environment(tmp_path: Path) -> None:
    code, out, _ = run_cli(["check", "serpentine", "--json", "--window", "10ms"])
    assert code == 0
    sources = json.loads(out)["settings"]["sources"]
    assert sources["profile"] == "gait file"  # serpentine names chen2007-planar-wheels
    assert sources["friction"] == "gait file" and sources["duration"] == "gait file"
    assert sources["window"] == "option" and sources["rate"] == "profile"
    gait = _short_gait(tmp_path)
    doc = yaml.safe_load(gait.read_text())
    assert doc.pop("environment")["friction"]
    gait.write_text(yaml.safe_dump(doc))
    code, out, _ = run_cli(["check", str(gait), "--json"])
    assert code == 0
    settings = json.loads(out)["settings"]
    assert settings["sources"]["profile"] == "default" and settings["profile"] == "chen2007-spatial"
    assert settings["sources"]["friction"] == "default" and settings["friction"] == 0.3


@pytest.mark.parametrize("value", ["nosuch", "chen2007-spatail", "   "])
def test_a_bad_gaitc_profile_is_exit_2_naming_the_variable(tmp_path: Path, monkeypatch, value: str) -> None:
    monkeypatch.setenv("GAITC_PROFILE", value)
    for args in (["check", str(_short_gait(tmp_path))], ["emulate", "--protocol", "mini-ssc", "--seconds", "0.1"],
                 ["sweep", str(_short_gait(tmp_path)), "--vary", "amplitude=5deg:10deg:5deg"]):
        code, _, err = run_cli(args)
        assert code == 2, (args, err)
        assert err.startswith("gaitc: error: GAITC_PROFILE: "), err
    if value == "chen2007-spatail":
        assert "did you mean 'chen2007-spatial'" in err
    code, _, err = run_cli(["check", str(_short_gait(tmp_path)), "--profile", "chen2007-spatial"])
    assert code == 0, err  # the option wins: the variable is not even read


def test_gaitc_port_is_the_default_port(tmp_path: Path, monkeypatch) -> None:
    gait = str(_short_gait(tmp_path))
    monkeypatch.setenv("GAITC_PORT", "loop://")
    code, out, err = run_cli(["stream", gait, "--json"])
    assert code == 0, err
    assert json.loads(out.splitlines()[-1])["port"] == "loop://"
    monkeypatch.setenv("GAITC_PORT", "lopp://x")
    code, _, err = run_cli(["stream", gait])
    assert code == 2
    assert err.startswith("gaitc: error: GAITC_PORT: unknown port URL scheme 'lopp://'") and "loop" in err
    code, out, err = run_cli(["stream", gait, "--port", "loop://", "--json"])
    assert code == 0, err  # the option wins


def test_gaitc_profile_never_replaces_the_robot_a_sequence_records(tmp_path: Path, monkeypatch) -> None:
    seq = tmp_path / "seq.json"
    code, _, err = run_cli(["compile", str(_short_gait(tmp_path)), "--target", "json", "-o", str(seq)])
    assert code == 0, err
    monkeypatch.setenv("GAITC_PROFILE", "chen2007-sim16")
    code, out, err = run_cli(["check", str(seq), "--json"])
    assert code == 0, err
    assert "warning" not in err
    settings = json.loads(out)["settings"]
    assert settings["profile"] == "chen2007-spatial" and settings["sources"]["profile"] == "sequence file"
    code, _, err = run_cli(["check", str(seq), "--profile", "chen2007-sim16"])  # an explicit one is used
    assert code == 2 and "the sequence has 8 joints and profile 'chen2007-sim16' has 15" in err, err
