"""Script targets: golden files of the built-in gaits, the Arduino header through gcc, and the Maestro
script memory rule (sizes worked out by hand from Pololu's compiler rules)."""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitc.errors import InputError
from gaitc.protocols.maestro_script import COMMAND_FAMILIES, COMMANDS, MINI_ONLY, ScriptError, compiled_size
from gaitc.targets import get_target
from tests.helpers import REFERENCE
from tests.test_targets_roundtrip import PROFILES, gait_random, gait_wave, make_traj

BUILTIN_GAITS = sorted(p.stem for p in (Path(__file__).parents[1] / "gaits").glob("*.yaml"))
SCRIPT_TARGETS = ["maestro-script", "ssc32", "arduino"]
GOLDEN_RATE = 5.0  # Hz: the built-in gaits at their default profile and duration, sampled coarsely


def test_every_builtin_gait_has_a_golden_case():
    golden = Path(__file__).parent / "golden"
    for target in SCRIPT_TARGETS:
        assert sorted(p.stem for p in (golden / target).iterdir()) == BUILTIN_GAITS, target


@pytest.mark.parametrize("target", SCRIPT_TARGETS)
@pytest.mark.parametrize("gait", BUILTIN_GAITS)
def test_golden(golden, target: str, gait: str) -> None:
    from gaitc.gait.compiler import compile_gait

    traj, profile = compile_gait(gait, rate=GOLDEN_RATE)
    t = get_target(target)
    golden(f"{target}/{gait}{t.suffix}", t.render(traj, profile))


# ----------------------------------------------------------------------------- Arduino through gcc

SHIM_ARDUINO = "#include <stdint.h>\nunsigned long micros(void);\nvoid delay(unsigned long ms);\n"
SHIM_SERVO = ("#include <stdint.h>\nclass Servo {\n public:\n  uint8_t attach(int pin, int min, int max);\n"
              "  void writeMicroseconds(int us);\n};\n")


def _render_header(tmp_path: Path) -> Path:
    p = PROFILES["rc6-gaps"]
    path = tmp_path / "gait.h"
    path.write_bytes(get_target("arduino").render(make_traj(p, gait_wave(p, 50)), p))
    return path


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc is not installed")
def test_arduino_header_compiles_as_plain_c(tmp_path: Path) -> None:
    header = _render_header(tmp_path)
    for std in ("c99", "c11"):
        run = subprocess.run(["gcc", "-fsyntax-only", "-x", "c", f"-std={std}", "-pedantic", "-Wall", "-Wextra",
                              "-Werror", str(header)], capture_output=True, text=True)
        assert run.returncode == 0, run.stderr


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc is not installed")
def test_arduino_header_table_is_what_a_c_program_reads(tmp_path: Path) -> None:
    # compile and run a host program that prints the table through the header's own accessor
    header = _render_header(tmp_path)
    main = tmp_path / "main.c"
    main.write_text('#include <stdio.h>\n#include "gait.h"\nint main(void) {\n  unsigned long k; uint8_t j;\n'
                    '  for (k = 0; k < GAITC_FRAMES; k++) for (j = 0; j < GAITC_JOINTS; j++)\n'
                    '    printf("%u\\n", (unsigned)gaitc_pulse(k, j));\n  return 0;\n}\n')
    exe = tmp_path / "main"
    build = subprocess.run(["gcc", "-std=c99", "-o", str(exe), str(main), "-I", str(header.parent)],
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    values = [int(v) for v in subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()]
    p = PROFILES["rc6-gaps"]
    expected = get_target("ssc32").to_units(gait_wave(p, 50), p)  # the same us line, via another target
    assert values == expected.ravel().tolist()


@pytest.mark.skipif(shutil.which("g++") is None, reason="g++ is not installed")
def test_arduino_player_sketch_compiles_against_a_servo_shim(tmp_path: Path) -> None:
    header = _render_header(tmp_path)
    text = header.read_text()
    comment = text[text.index("/*"):text.index("*/")]
    sketch_lines = [line[3:] if line.startswith(" * ") else "" for line in comment.splitlines()]
    start = next(i for i, line in enumerate(sketch_lines) if line.startswith("// gait.ino"))
    sketch = "\n".join(sketch_lines[start:])
    (tmp_path / "Arduino.h").write_text(SHIM_ARDUINO)
    (tmp_path / "Servo.h").write_text(SHIM_SERVO)
    (tmp_path / "sketch.cpp").write_text('#include "Arduino.h"\n' + sketch)
    run = subprocess.run(["g++", "-fsyntax-only", "-Wall", "-Wextra", "-Werror", "-I", str(tmp_path),
                          str(tmp_path / "sketch.cpp")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr


def test_arduino_pins_option_and_refusals():
    p = PROFILES["rc6-gaps"]
    traj = make_traj(p, gait_wave(p, 10))
    with_pins = replace(p, controller=replace(p.controller, options={"pins": [2, 3, 4, 5, 6, 7]}))
    assert b"gaitc_pins[GAITC_JOINTS] = {2, 3, 4, 5, 6, 7};" in get_target("arduino").render(traj, with_pins)
    bad = replace(p, controller=replace(p.controller, options={"pins": [2, 2, 4, 5, 6, 7]}))
    with pytest.raises(InputError, match="distinct"):
        get_target("arduino").render(traj, bad)
    long = make_traj(p, gait_wave(p, 2800))  # 2800 x 6 x 2 = 33600 bytes > 32767
    with pytest.raises(InputError, match="33600 bytes"):
        get_target("arduino").render(long, p)


# ----------------------------------------------------------------------------- Maestro script memory

EXAMPLE = REFERENCE / "maestro-script-example.txt"


def test_size_of_the_reference_example_script():
    # by hand: "10 0 speed" x2 = 2 x (LITERAL8_N 2+2, SPEED 1) = 10; three "4000 6000 pose" =
    # 3 x (LITERAL_N 2+4, call 1) = 21; REPEAT 3; sub pose: 2 x (LITERAL8 2 + SERVO 1) + call 1 +
    # (LITERAL 3 + DELAY 1) + RETURN 1 = 12; sub wait_move: GET_MOVING_STATE 1 + WHILE 3 + REPEAT 3 +
    # RETURN 1 = 8. Total 54.
    size = compiled_size(EXAMPLE.read_text())
    assert size.bytes == 54
    assert size.subroutines == ("pose", "wait_move")


@pytest.mark.parametrize(("script", "size"), [
    ("5", 2), ("300", 3), ("1 2 3", 5), ("300 1", 6), ("0x10 servo", 3), ("1 # 2 3\n4", 4),
    ("begin repeat", 3), ("1 if 2 else 3 endif", 2 + 3 + 2 + 3 + 2), ("sub a return a", 2),
    ("1 2\n3 servo", 6), ("1 begin 2 repeat", 2 + 2 + 3), ("quit", 1),
])
def test_size_rules(script: str, size: int):
    assert compiled_size(script).bytes == size


@pytest.mark.parametrize("family", sorted(COMMAND_FAMILIES))
def test_every_command_of_every_family_is_one_byte(family: str):
    for word in COMMAND_FAMILIES[family]:
        assert compiled_size(f"1 {word.lower()} 2", mini=True).bytes == 2 + 1 + 2, word


@st.composite
def _closed_script(draw) -> str:
    """A script without subroutines whose blocks are all closed."""
    parts = []
    previous = None
    for kind in draw(st.lists(st.sampled_from(["lits", "command", "loop", "if", "label"]), max_size=12)):
        # two literal runs in a row are one run: with the next part's leading literal it stays
        # within the Micro's 32 literals, so the script itself is valid
        if kind == "lits" and previous == "lits":
            continue
        previous = kind
        if kind == "lits":
            parts.append(" ".join(map(str, draw(st.lists(st.integers(0, 65535), min_size=1, max_size=30)))))
        elif kind == "command":
            parts.append(draw(st.sampled_from(sorted(COMMANDS - MINI_ONLY))))
        elif kind == "loop":
            parts.append("begin 3 while 4 5 repeat")
        elif kind == "if":
            parts.append(draw(st.sampled_from(["1 if 2 endif", "1 if 2 else 300 endif"])))
        else:
            parts.append("here: goto here")
    return " ".join(parts)


@settings(max_examples=200, deadline=None)
@given(a=_closed_script(), b=_closed_script(), mini=st.booleans())
def test_sizes_add_across_a_command(a: str, b: str, mini: bool):
    """Instructions do not reach across a command: the size of ``a quit b`` is theirs plus one."""
    whole = compiled_size(f"{a}\nquit\n{b}", mini=mini).bytes
    assert whole == compiled_size(a, mini=mini).bytes + 1 + compiled_size(b, mini=mini).bytes


def test_calls_after_the_128th_subroutine_take_three_bytes_and_the_micro_refuses_them():
    subs = "".join(f"sub s{k} return\n" for k in range(130))
    script = "s0 s127 s128 s129 quit\n" + subs
    assert compiled_size(script, mini=True).bytes == 1 + 1 + 3 + 3 + 1 + 130
    with pytest.raises(ScriptError, match="128"):
        compiled_size(script, mini=False)


def test_micro_limits():
    with pytest.raises(ScriptError, match="Mini Maestro"):
        compiled_size("1 2 pwm", mini=False)
    assert compiled_size("1 2 pwm", mini=True).bytes == 5
    with pytest.raises(ScriptError, match="32 literals"):
        compiled_size(" ".join(["1"] * 33), mini=False)
    with pytest.raises(ScriptError, match="unknown"):
        compiled_size("no_such_sub")


def test_generated_script_size_matches_the_hand_formula():
    # J = 5 channels on a Micro, every channel changes every frame (random gait), T frames:
    # speeds 5 x (LITERAL8_N 4 + SPEED 1); first frame LITERAL_N 2+2(J+1) + call; wait 7; "d0 delay" 3;
    # T-1 frames x (2 + 2(J+1) + 1); quit 1; sub: J x (LITERAL8 2 + SERVO 1) + DELAY + RETURN
    p = PROFILES["micro5"]
    frames, j = 20, 5
    script = get_target("maestro-script").render(make_traj(p, gait_random(p, frames)), p).decode()
    expected = 5 * j + frames * (2 * j + 5) + 7 + 3 + 1 + 3 * j + 2
    assert compiled_size(script, mini=False).bytes == expected
    assert f"compiled size: {expected} bytes" in script
    assert "Micro Maestro 6 (1024 bytes): fits" in script


def test_script_that_does_not_fit_the_model_is_refused_with_its_size():
    p = PROFILES["micro5"]
    traj = make_traj(p, gait_random(p, 80))  # 80 x 15 bytes > 1024
    with pytest.raises(InputError, match=r"Micro Maestro 6: (\d+) bytes > 1024") as e:
        get_target("maestro-script").render(traj, p)
    assert "frames would fit" in str(e.value)
    # the same script fits a Mini Maestro
    mini = replace(p, controller=replace(p.controller, model="mini12"))
    text = get_target("maestro-script").render(traj, mini).decode()
    assert "Mini Maestro 12/18/24 (8192 bytes): fits" in text and "Micro Maestro 6 (1024 bytes): does not fit" in text
    big = make_traj(mini, gait_random(mini, 600))  # 600 x 15 bytes > 8192
    with pytest.raises(InputError, match=r"is (\d{4,}) bytes; the Mini Maestro 12 has 8192"):
        get_target("maestro-script").render(big, mini)


def test_script_channels_must_exist_on_the_model():
    p = PROFILES["rc8"]  # channels 0-7
    micro = replace(p, controller=replace(p.controller, model="micro6"))
    with pytest.raises(InputError, match="channels 0-5"):
        get_target("maestro-script").render(make_traj(p, gait_wave(p, 5)), micro)


def test_holding_frames_become_plain_delays():
    p = PROFILES["micro5"]
    angles = np.repeat(gait_wave(p, 4), 3, axis=0)  # every frame held for 3 frames
    text = get_target("maestro-script").render(make_traj(p, angles), p).decode()
    body = [line for line in text.splitlines() if line and not line.startswith("#")]
    assert sum(1 for line in body if line.endswith(" delay") and len(line.split()) == 2) == 1 + 2 * 4
