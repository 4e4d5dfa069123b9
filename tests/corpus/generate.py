"""Generate the hostile-input corpus in tests/data/hostile/ (gait, profile and sequence files).

    python tests/corpus/generate.py          # rewrite tests/data/hostile/ (commit the result)
    python tests/corpus/generate.py --check  # exit 1 if the committed corpus differs from the script's

Every file is a small valid gait, profile or compiled sequence with one hostile change, so each must
be refused with exit 2 and a location (tests/test_hostile_corpus.py runs them all). The classes:
object-constructing and malformed tags, alias bombs and recursive aliases, deep nesting, merge keys,
binary and undecodable content, NaN/inf/huge/400-digit numbers in every numeric field, over-long
text, huge counts (samples, links, channels), profile values out of their physical bounds, and
random fuzz: seeded byte-level damage and hostile tokens dropped at random value positions. To grow
the corpus, add a case (or raise FUZZ) here and rerun; nothing here depends on the clock.
"""

from __future__ import annotations

import json
import random
import shutil
import sys
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "data" / "hostile"
FUZZ = 60  # random cases per fuzz family
SEED = 20071

GAIT = """\
gait: hostile
description: a valid gait; each corpus file breaks one thing
kind: lateral-rolling
amplitude: {pitch: 20deg, yaw: 20deg}
waves: 1
phase: 90deg
n: {pitch: 4, yaw: 4}
offset: 0deg
direction: forward
rate: 30 Hz
motion: {frequency: 0.3 Hz, duration: 2 s, ramp: 0.5 s}
environment: {friction: 0.3, slope: 0deg}
"""

GAIT_SPEED = """\
gait: hostile-speed
kind: traveling-wave
amplitude: 30deg
waves: 1
motion: {speed: 5 cm/s, duration: 2 s, accel: 0.1 m/s^2}
"""

SEQUENCE = """\
gait: hostile-sequence
blend: 0.5 s
sequence:
  - kind: traveling-wave
    amplitude: 30deg
    waves: 1
    motion: {speed: 5 cm/s, duration: 2 s, ramp: 0.5 s}
  - use: flapping
    motion: {duration: 2 s, ramp: 0.5 s}
"""

PROFILE = """\
profile: hostile-profile
description: a valid profile; each corpus file breaks one thing
links:
  default: {length: 7 cm, mass: 0.1 kg, size: [7 cm, 3.3 cm, 5.5 cm], inertia: 1e-4 kg m^2}
  count: 9
  head: {name: head, length: 14 cm, mass: 0.2 kg, size: [14 cm, 3.3 cm, 5.5 cm]}
joints:
  axes: [pitch, yaw, pitch, yaw, pitch, yaw, pitch, yaw]
servo:
  range: [-90deg, 90deg]
  pulse: [500 us, 2500 us]
  max_speed: 300 deg/s
  max_accel: 3000 deg/s^2
  stall_torque: 1.5 N m
  stall_deflection: 3deg
  torque_margin: 0.8
controller:
  protocol: mini-ssc
  baud: 9600
  rate: 30 Hz
  channels: [0, 1, 2, 3, 4, 5, 6, 7]
  device: 12
  options: {ssc_pulse: [500 us, 2500 us]}
calibration:
  offset: [0deg, 0deg, 0deg, 0deg, 0deg, 0deg, 0deg, 0deg]
  sign: [1, 1, 1, 1, 1, 1, 1, 1]
home: [0, 0, 0, 0, 0, 0, 0, 0]
"""

PROFILE_TICKS = """\
profile: hostile-bus
links:
  default: {length: 6 cm, mass: 80 g}
  count: 9
joints:
  axes: [pitch, yaw, pitch, yaw, pitch, yaw, pitch, yaw]
servo:
  range: [-100deg, 100deg]
  ticks: {centre: 2048, per_turn: 4096, min: 0, max: 4095}
  max_speed: 342 deg/s
  stall_torque: 1.4 N m
controller:
  protocol: dynamixel2
  baud: 1000000
  rate: 50 Hz
  channels: [1, 2, 3, 4, 5, 6, 7, 8]
"""

# (template, the text just before one numeric value, the value as written, its unit, the field's path)
GAIT_FIELDS = [
    (GAIT, "{pitch: ", "20deg", "deg", "amplitude.pitch"),
    (GAIT, "yaw: ", "20deg", "deg", "amplitude.yaw"),
    (GAIT, "waves: ", "1", "", "waves"),
    (GAIT, "phase: ", "90deg", "deg", "phase"),
    (GAIT, "n: {pitch: ", "4", "", "n.pitch"),
    (GAIT, "pitch: 4, yaw: ", "4", "", "n.yaw"),
    (GAIT, "offset: ", "0deg", "deg", "offset"),
    (GAIT, "rate: ", "30 Hz", "Hz", "rate"),
    (GAIT, "frequency: ", "0.3 Hz", "Hz", "motion.frequency"),
    (GAIT, "duration: ", "2 s", "s", "motion.duration"),
    (GAIT, "ramp: ", "0.5 s", "s", "motion.ramp"),
    (GAIT, "friction: ", "0.3", "", "environment.friction"),
    (GAIT, "slope: ", "0deg", "deg", "environment.slope"),
    (GAIT_SPEED, "speed: ", "5 cm/s", "cm/s", "motion.speed"),
    (GAIT_SPEED, "accel: ", "0.1 m/s^2", "m/s^2", "motion.accel"),
    (GAIT_SPEED, "amplitude: ", "30deg", "deg", "amplitude"),
    (SEQUENCE, "blend: ", "0.5 s", "s", "blend"),
]
PROFILE_FIELDS = [
    (PROFILE, "default: {length: ", "7 cm", "cm", "links.default.length"),
    (PROFILE, "cm, mass: ", "0.1 kg", "kg", "links.default.mass"),
    (PROFILE, "size: [", "7 cm", "cm", "links.default.size[0]"),
    (PROFILE, "inertia: ", "1e-4 kg m^2", "kg m^2", "links.default.inertia"),
    (PROFILE, "count: ", "9", "", "links.count"),
    (PROFILE, "head, length: ", "14 cm", "cm", "links.head.length"),
    (PROFILE, "14 cm, mass: ", "0.2 kg", "kg", "links.head.mass"),
    (PROFILE, "range: [", "-90deg", "deg", "servo.range[0]"),
    (PROFILE, "range: [-90deg, ", "90deg", "deg", "servo.range[1]"),
    (PROFILE, "  pulse: [", "500 us", "us", "servo.pulse[0]"),
    (PROFILE, "  pulse: [500 us, ", "2500 us", "us", "servo.pulse[1]"),
    (PROFILE, "max_speed: ", "300 deg/s", "deg/s", "servo.max_speed"),
    (PROFILE, "max_accel: ", "3000 deg/s^2", "deg/s^2", "servo.max_accel"),
    (PROFILE, "stall_torque: ", "1.5 N m", "N m", "servo.stall_torque"),
    (PROFILE, "stall_deflection: ", "3deg", "deg", "servo.stall_deflection"),
    (PROFILE, "torque_margin: ", "0.8", "", "servo.torque_margin"),
    (PROFILE, "baud: ", "9600", "", "controller.baud"),
    (PROFILE, "  rate: ", "30 Hz", "Hz", "controller.rate"),
    (PROFILE, "channels: [", "0", "", "controller.channels[0]"),
    (PROFILE, "device: ", "12", "", "controller.device"),
    (PROFILE, "ssc_pulse: [", "500 us", "us", "controller.options.ssc_pulse[0]"),
    (PROFILE, "offset: [", "0deg", "deg", "calibration.offset[0]"),
    (PROFILE, "sign: [", "1", "", "calibration.sign[0]"),
    (PROFILE, "home: [", "0", "", "home[0]"),
    (PROFILE_TICKS, "centre: ", "2048", "", "servo.ticks.centre"),
    (PROFILE_TICKS, "per_turn: ", "4096", "", "servo.ticks.per_turn"),
    (PROFILE_TICKS, "min: ", "0", "", "servo.ticks.min"),
    (PROFILE_TICKS, "max: ", "4095", "", "servo.ticks.max"),
]

DIGITS400 = "1" * 400
# hostile replacements of one number (the field's unit is kept where the number had one)
NUMBERS = {
    "nan": ".nan",
    "inf": ".inf",
    "neg-inf": "-.inf",
    "nan-word": "NaN",
    "nan-unit": "nan UNIT",
    "inf-unit": "inf UNIT",
    "e400": "1e400 UNIT",
    "neg-e400": "-1e400 UNIT",
    "float-max": "1.0e+308", "float-max-str": "1.0e308",
    "e308-unit": "1e308 UNIT",
    "digits400": DIGITS400,
    "digits400-unit": f"{DIGITS400} UNIT",
    "hex5000": "0x" + "f" * 5000,
    "tag-int": '!!int "abc"',
    "tag-float": '!!float "x"',
    "long-text": "1" + " " * 5000 + "x UNIT",
    "tiny": "1e-300 UNIT",
}
ANGLE_NUMBERS = {"pi-nan": '"1e400pi/1e400"', "pi-inf": '"pi/1e-400"', "pi-huge": '"1e300 pi"'}


def _replace_number(template: str, before: str, value: str, unit: str, token: str) -> str:
    """``template`` with ``value`` (first found after ``before``) replaced by ``token`` (UNIT: ``unit``)."""
    anchor = before + value
    assert anchor in template, anchor
    return template.replace(anchor, before + token.replace("UNIT", unit).rstrip(), 1)


def _cases() -> list[dict]:
    cases: list[dict] = []

    def add(name: str, role: str, cls: str, text: str | bytes, line: bool = True, ext: str | None = None) -> None:
        ext = ext or {"gait": "yaml", "profile": "yaml", "sequence": "json"}[role]
        data = text.encode("utf-8") if isinstance(text, str) else text
        cases.append({"file": f"{role}-{name}.{ext}", "as": role, "class": cls, "line": line, "data": data})

    # -- NaN / inf / huge / malformed numbers in every numeric field ---------------------------------
    for role, fields in (("gait", GAIT_FIELDS), ("profile", PROFILE_FIELDS)):
        for template, before, value, unit, field in fields:
            tokens = dict(NUMBERS)
            if unit == "deg":
                tokens.update(ANGLE_NUMBERS)
            for label, token in tokens.items():
                if label == "tiny" and field not in ("servo.ticks.per_turn", "controller.rate", "motion.duration"):
                    continue  # a tiny positive value is valid for most fields
                add(f"{field}-{label}", role, "number", _replace_number(template, before, value, unit, token))

    # -- tags ------------------------------------------------------------------------------------------
    tags = {
        "python-apply": '!!python/object/apply:os.system ["touch PWNED"]',
        "python-new": '!!python/object/new:subprocess.Popen [["touch", "PWNED"]]',
        "python-name": "!!python/name:os.system",
        "python-module": "!!python/module:os",
        "binary": "!!binary aGVsbG8=",
        "set": "!!set {a, b}",
        "omap": "!!omap [a: 1]",
        "pairs": "!!pairs [a: 1]",
        "local": "!hostile x",
        "verbatim": "!<tag:example.com,2000:x> y",
        "int-abc": '!!int "abc"',
        "float-x": '!!float "x"',
        "bool-maybe": '!!bool "maybe"',
        "null-x": '!!null "x"',
        "map-on-scalar": "!!map x",
        "seq-on-map": "!!seq {a: 1}",
        "str-on-map": "!!str {a: 1}",
    }
    for label, tag in tags.items():
        add(f"tag-{label}-gait", "gait", "tag", GAIT.replace("gait: hostile", f"gait: {tag}"))
        add(f"tag-{label}-amplitude", "gait", "tag", GAIT.replace("phase: 90deg", f"phase: {tag}"))
        add(f"tag-{label}", "profile", "tag", PROFILE.replace("max_speed: 300 deg/s", f"max_speed: {tag}"))

    # -- aliases: bombs and recursion --------------------------------------------------------------------
    laughs = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    laughs += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 9)]
    add("alias-billion-laughs", "gait", "alias", GAIT + "\n".join(laughs) + "\n")
    maps = ["m0: &m0 {a: 1, b: 2, c: 3, d: 4, e: 5, f: 6, g: 7, h: 8, i: 9}"]
    maps += [f"m{i}: &m{i} {{" + ", ".join(f"k{k}: *m{i - 1}" for k in range(9)) + "}" for i in range(1, 9)]
    add("alias-mapping-bomb", "profile", "alias", PROFILE + "\n".join(maps) + "\n")
    merges = ["b0: &b0 {" + ", ".join(f"x{k}: {k}" for k in range(50)) + "}"]
    merges += [f"b{i}: &b{i} {{<<: [" + ", ".join([f"*b{i - 1}"] * 10) + f"], y{i}: 1}}" for i in range(1, 8)]
    add("alias-merge-bomb", "gait", "alias", GAIT + "\n".join(merges) + "\n")
    add("alias-recursive-seq", "gait", "alias", GAIT.replace("offset: 0deg", "offset: &r [1, *r]"))
    add("alias-recursive-map", "profile", "alias", PROFILE.replace("servo:\n", "servo: &s\n  self: *s\n"))
    add("alias-recursive-merge", "gait", "alias", GAIT.replace("motion: {", "motion: &m {<<: *m, "))
    add("alias-undefined", "gait", "alias", GAIT.replace("waves: 1", "waves: *nowhere"))
    chain = ["c0: &c0 [1]"] + [f"c{i}: &c{i} [*c{i - 1}]" for i in range(1, 120)]
    add("alias-deep-chain", "gait", "alias", GAIT + "\n".join(chain) + "\n")

    # -- nesting ---------------------------------------------------------------------------------------
    for depth in (100, 5000):
        add(
            f"deep-flow-seq-{depth}", "gait", "nesting", GAIT.replace("waves: 1", "waves: " + "[" * depth + "]" * depth)
        )
        add(
            f"deep-flow-map-{depth}",
            "profile",
            "nesting",
            PROFILE.replace("device: 12", "device: " + "{a: " * depth + "1" + "}" * depth),
        )
    block = "".join(f"{'  ' * i}k{i}:\n" for i in range(200)) + "  " * 200 + "x: 1\n"
    add("deep-block", "gait", "nesting", GAIT + block)
    add("deep-sequence-items", "gait", "nesting", GAIT + "extra: " + "- " * 500 + "x\n")

    # -- merge keys and structure ------------------------------------------------------------------------
    add("merge-scalar", "gait", "merge", GAIT.replace("waves: 1", "<<: 5\nwaves: 1"))
    add("merge-list-of-scalars", "gait", "merge", GAIT.replace("waves: 1", "<<: [1, 2]\nwaves: 1"))
    add("merge-list-scalar", "profile", "merge", PROFILE.replace("servo:\n", "servo:\n  <<: [x]\n"))
    add("duplicate-key", "gait", "structure", GAIT + "waves: 2\n")
    add("complex-key", "gait", "structure", GAIT + "? [a, b]\n: 1\n")
    add("bool-key", "profile", "structure", PROFILE + "true: 1\n")
    add("two-documents", "gait", "structure", GAIT + "---\n" + GAIT)
    add("unclosed-flow", "gait", "structure", GAIT.replace("motion: {", "motion: {{"))
    add("tab-indent", "profile", "structure", PROFILE.replace("  count: 9", "\tcount: 9"))
    add("list-top", "gait", "structure", "- " + GAIT.replace("\n", "\n  "), line=False)
    add("scalar-top", "profile", "structure", "just a sentence\n", line=False)
    add("empty", "gait", "structure", "", line=False)
    add("comment-only", "profile", "structure", "# nothing here\n", line=False)

    # -- binary and undecodable content --------------------------------------------------------------------
    rng = random.Random(SEED)
    add("binary-random", "gait", "binary", bytes(rng.randrange(256) for _ in range(4096)))
    add("binary-png", "profile", "binary", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256)))
    add("binary-gzip", "gait", "binary", b"\x1f\x8b\x08\x00" + bytes(rng.randrange(256) for _ in range(512)))
    add("binary-nul", "gait", "binary", GAIT.replace("waves: 1", "waves: 1\x00").encode())
    add(
        "binary-latin1", "profile", "binary", PROFILE.replace("hostile-profile", "hostile-profil\xe9").encode("latin-1")
    )
    add("binary-utf16", "gait", "binary", GAIT.encode("utf-16"))
    add("binary-control", "gait", "binary", GAIT.replace("phase: 90deg", "phase: 90deg\x07\x1b"))
    add("binary-lone-surrogate", "profile", "binary", PROFILE.encode() + b"\nnotes: \xed\xa0\x80\n")

    # -- over-long text ------------------------------------------------------------------------------------
    add("long-quantity", "gait", "text", GAIT.replace("phase: 90deg", "phase: " + "9" * 20_000 + "deg"))
    add("regex-backtrack", "gait", "text", GAIT.replace("phase: 90deg", 'phase: "2' + " " * 20_000 + 'x pi"'))
    add("long-unit", "profile", "text", PROFILE.replace("max_speed: 300 deg/s", "max_speed: 300 " + "d" * 10_000))
    add("long-key", "gait", "text", GAIT + "k" * 100_000 + ": 1\n")

    # -- huge counts: work a file may ask for ----------------------------------------------------------------
    add("count-duration", "gait", "count", GAIT.replace("duration: 2 s", "duration: 1e9 s"))
    add(
        "count-rate-day",
        "gait",
        "count",
        GAIT.replace("rate: 30 Hz", "rate: 10 kHz").replace("duration: 2 s", "duration: 86400 s"),
    )
    add("count-check-memory", "gait", "count", GAIT.replace("duration: 2 s", "duration: 200000 s"))
    add("count-waves", "gait", "count", GAIT.replace("waves: 1", "waves: 1000000"))
    add("count-n", "gait", "count", GAIT.replace("pitch: 4", "pitch: 1000000000"))
    add("count-links", "profile", "count", PROFILE.replace("count: 9", "count: 1000000000"))
    add("count-links-channels", "profile", "count", PROFILE.replace("count: 9", "count: 300"))
    add("count-baud", "profile", "count", PROFILE.replace("baud: 9600", "baud: 99999999999999999999"))
    add("count-channel", "profile", "count", PROFILE.replace("[0, 1,", "[1000000000, 1,"))
    add("count-blend", "gait", "count", SEQUENCE.replace("blend: 0.5 s", "blend: 1e12 s"))

    # -- profile values out of their physical bounds ------------------------------------------------------------
    bounds = {
        "ssc-pulse-zero-width": ("ssc_pulse: [500 us, 2500 us]", "ssc_pulse: [1500 us, 1500 us]"),
        "ssc-pulse-inverted": ("ssc_pulse: [500 us, 2500 us]", "ssc_pulse: [2500 us, 500 us]"),
        "ssc-pulse-disjoint": ("ssc_pulse: [500 us, 2500 us]", "ssc_pulse: [3000 us, 4000 us]"),
        "ssc-pulse-one": ("ssc_pulse: [500 us, 2500 us]", "ssc_pulse: [500 us]"),
        "ssc-pulse-bare": ("ssc_pulse: [500 us, 2500 us]", "ssc_pulse: [500, 2500]"),
        "ssc-pulse-scalar": ("ssc_pulse: [500 us, 2500 us]", "ssc_pulse: 500 us"),
        "pulse-inverted": ("pulse: [500 us, 2500 us]", "pulse: [2500 us, 500 us]"),
        "pulse-zero-width": ("pulse: [500 us, 2500 us]", "pulse: [1500 us, 1500 us]"),
        "range-inverted": ("range: [-90deg, 90deg]", "range: [90deg, -90deg]"),
        "torque-margin-over-one": ("torque_margin: 0.8", "torque_margin: 1.1"),
    }
    for label, (old, new) in bounds.items():
        add(label, "profile", "bounds", PROFILE.replace(old, new))
    ticks = {
        "per-turn-tiny": ("per_turn: 4096", "per_turn: 1.0e-300"),
        "per-turn-zero": ("per_turn: 4096", "per_turn: 0"),
        "per-turn-huge": ("per_turn: 4096", "per_turn: 1.0e+300"),
        "ticks-min-eq-max": ("min: 0, max: 4095", "min: 2048, max: 2048"),
        "ticks-inverted": ("min: 0, max: 4095", "min: 4095, max: 0"),
    }
    for label, (old, new) in ticks.items():
        add(label, "profile", "bounds", PROFILE_TICKS.replace(old, new))

    # -- compiled sequences (JSON and CSV) ------------------------------------------------------------------------
    joints = [{"name": f"j{i + 1}", "axis": "pitch" if i % 2 == 0 else "yaw"} for i in range(8)]
    base = {
        "format": "gaitc-trajectory/1",
        "gait": {"name": "hostile", "hash": "0"},
        "profile": {"name": "chen2007-spatial", "hash": "0"},
        "rate": 30.0,
        "time": [0.0, 1 / 30, 2 / 30],
        "joints": joints,
        "angles": [[0.0] * 8, [0.01] * 8, [0.02] * 8],
    }
    text = json.dumps(base)
    seq_tokens = {
        "nan": "NaN",
        "inf": "Infinity",
        "neg-inf": "-Infinity",
        "e999": "1e999",
        "digits400": DIGITS400,
        "digits5000": "9" * 5000,
    }
    for label, token in seq_tokens.items():
        add(f"rate-{label}", "sequence", "number", text.replace('"rate": 30.0', f'"rate": {token}'))
        add(f"time-{label}", "sequence", "number", text.replace('"time": [0.0', f'"time": [{token}'))
        add(f"angle-{label}", "sequence", "number", text.replace("[0.01, ", f"[{token}, ", 1))
    add(
        "deep-nesting",
        "sequence",
        "nesting",
        text.replace('"gait": {', '"extra": ' + "[" * 20_000 + "]" * 20_000 + ', "gait": {'),
    )
    add("binary", "sequence", "binary", bytes(rng.randrange(256) for _ in range(2048)))
    add("invalid-utf8", "sequence", "binary", text.encode().replace(b"hostile", b"host\xffile"))
    add("nul", "sequence", "binary", text.replace('"hostile"', '"host\x00ile"'))
    add("truncated", "sequence", "structure", text[: len(text) // 2])
    header = "time_s," + ",".join(f"j{i + 1}_rad" for i in range(8))
    rows = ["0," + ",".join(["0"] * 8), "0.0333333333," + ",".join(["0.01"] * 8)]
    for label, token in {"nan": "nan", "inf": "inf", "e999": "1e999", "digits400": DIGITS400}.items():
        add(
            f"csv-{label}",
            "sequence",
            "number",
            "\n".join([header, rows[0], rows[1].replace("0.01", token, 1)]) + "\n",
            line=False,
            ext="csv",
        )
    add("csv-field-200k", "sequence", "text", "\n".join([header, rows[0], "0.1," + "1" * 200_000]) + "\n", ext="csv")
    add("csv-binary", "sequence", "binary", header.encode() + b"\n\x00\xff\xfe" + bytes(range(200)), ext="csv")
    add("csv-quote", "sequence", "structure", "\n".join([header, '0,"0' + ",0" * 7]) + "\n", ext="csv")

    # -- fuzz: seeded byte damage and hostile tokens at random value positions --------------------------------------
    import re

    # values that are not free text (a name or description may hold any text)
    values = [
        (t, m.start(2), m.end(2))
        for t in (GAIT, PROFILE)
        for m in re.finditer(r"(\w+): ([^\s{\[][^,}\]\n]*)", t)
        if m[1] not in ("gait", "profile", "description", "name")
    ]
    # tokens refused wherever a value stands: at load, before any schema is applied
    hostile = [
        ".nan",
        ".inf",
        "-.inf",
        "1.0e308",
        DIGITS400,
        "0x" + "f" * 5000,
        *tags.values(),
        "*undefined",
        "&a [*a]",
        "[" * 300 + "]" * 300,
    ]
    for k in range(FUZZ):
        template, start, end = values[rng.randrange(len(values))]
        token = hostile[rng.randrange(len(hostile))]
        role = "gait" if template is GAIT else "profile"
        add(f"fuzz-token-{k:03d}", role, "fuzz", template[:start] + token + template[end:])
    for k in range(FUZZ):
        template = GAIT if k % 2 else PROFILE
        data = bytearray(template.encode())
        for _ in range(1 + rng.randrange(4)):  # invalid UTF-8 lead bytes, NULs: never valid YAML
            data[rng.randrange(len(data))] = rng.choice([0x00, 0xC0, 0xFF, 0xFE, 0x80, 0x01])
        add(f"fuzz-bytes-{k:03d}", "gait" if k % 2 else "profile", "fuzz", bytes(data))
    return cases


def write(out: Path) -> list[dict]:
    """Write every case under ``out`` (replacing it) and its MANIFEST.json; the manifest entries."""
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    manifest = []
    for case in _cases():
        (out / case["file"]).write_bytes(case["data"])
        manifest.append({k: case[k] for k in ("file", "as", "class", "line")})
    (out / "MANIFEST.json").write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
    return manifest


def main(argv: list[str]) -> int:
    if "--check" in argv:
        import filecmp
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            write(Path(tmp) / "hostile")
            cmp = filecmp.dircmp(Path(tmp) / "hostile", OUT)
            stale = cmp.left_only + cmp.right_only + cmp.diff_files
            if stale:
                print(f"tests/data/hostile/ is out of date ({len(stale)} files): rerun tests/corpus/generate.py")
                return 1
        return 0
    manifest = write(OUT)
    print(f"wrote {len(manifest)} hostile files to {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
