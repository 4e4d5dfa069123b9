"""Round trips: every target's output read back to joint angles by decoders written here.

The decoders parse the bytes (or the script, or the C table) from the protocol descriptions in
shared/reference, with their own CRC-7, CRC-16, checksum and unstuffing code, and turn units back
into angles with their own formulas. Nothing from gaitc.protocols or gaitc.targets.calibration is used to
decode. Decoded angles must be within half a unit of the requested ones (within one unit where a
range end is not a whole unit and the value was kept inside the range).
"""

from __future__ import annotations

import math
import re
from dataclasses import replace

import numpy as np
import pytest

from gaitc.targets import get_target
from gaitc.types import Controller, Joint, JointInfo, Link, Profile, Provenance, Servo, Ticks, Trajectory

DEG = math.pi / 180


# ----------------------------------------------------------------------------- profiles


def make_profile(name: str, servo: Servo, channels: list[int], controller: Controller,
                 offsets: list[float] | None = None, signs: list[int] | None = None) -> Profile:
    n = len(channels)
    links = tuple(Link(f"l{k}", 0.07, 0.1, (0.07, 0.03, 0.03), (1e-5, 1e-5, 1e-5)) for k in range(n + 1))
    joints = tuple(
        Joint(f"j{k + 1}", "pitch" if k % 2 == 0 else "yaw", servo, (offsets or [0.0] * n)[k], (signs or [1] * n)[k])
        for k in range(n)
    )
    return Profile(name, "round-trip test robot", links, joints, replace(controller, channels=tuple(channels)))


def rc(lo: float, hi: float, pulse: tuple[float, float]) -> Servo:
    return Servo((lo, hi), 300 * DEG, 1.0, 0.8, pulse=pulse)


def bus(lo: float, hi: float, ticks: Ticks) -> Servo:
    return Servo((lo, hi), 300 * DEG, 1.0, 0.8, ticks=ticks)


PROFILES = {
    # 8 R/C servos on a Mini Maestro 12, calibration offsets and a reversed servo
    "rc8": make_profile("rc8", rc(-90 * DEG, 90 * DEG, (500.0, 2500.0)), list(range(8)),
                        Controller("maestro", 115200, 20.0, model="mini12"),
                        [0, 2 * DEG, -1 * DEG, 0, 3 * DEG, 0, 0, -2 * DEG], [1, -1, 1, 1, -1, 1, 1, 1]),
    # asymmetric range, odd pulse range, channels with gaps, CRC on, device 5, Mini Maestro 18
    "rc6-gaps": make_profile("rc6-gaps", rc(-80 * DEG, 100 * DEG, (600.0, 2400.0)), [0, 2, 3, 4, 9, 10],
                             Controller("pololu", 57600, 20.0, model="mini18", device=5, crc=True),
                             [5 * DEG, 0, 0, -5 * DEG, 0, 10 * DEG], [1, 1, -1, 1, 1, -1]),
    # a Micro Maestro 6: no Set Multiple Targets, 1 KB of script
    "micro5": make_profile("micro5", rc(-60 * DEG, 60 * DEG, (992.0, 2000.0)), [4, 3, 2, 1, 0],
                           Controller("maestro", 9600, 20.0, model="micro6")),
    # Mini SSC with the Maestro's default 8-bit mapping given as options: 1050-1950 us = positions 7-247
    "ssc-opt": make_profile("ssc-opt", rc(-90 * DEG, 90 * DEG, (1050.0, 1950.0)), [0, 1, 2, 3, 8, 9],
                            Controller("mini-ssc", 9600, 20.0,
                                       options={"ssc_pulse": ["1023.75 us", "1976.25 us"]})),
    "dxl-x": make_profile("dxl-x", bus(-100 * DEG, 100 * DEG, Ticks(2048, 4096, 0, 4095)), list(range(1, 9)),
                          Controller("dynamixel2", 1_000_000, 20.0), signs=[1, -1] * 4),
    # AX-12: 1024 ticks per 300 deg; the +149 deg end is not a whole tick (1020.59)
    "ax12": make_profile("ax12", bus(-150 * DEG, 149 * DEG, Ticks(512, 1228.8, 0, 1023)), [1, 2, 3, 4, 5, 6],
                         Controller("dynamixel1", 1_000_000, 20.0), offsets=[0, 0, 0, 0, 0, 10 * DEG]),
    "lx16a": make_profile("lx16a", bus(-120 * DEG, 120 * DEG, Ticks(500, 1500, 0, 1000)), [1, 2, 3, 4, 5, 6],
                          Controller("lx16a", 115200, 20.0), signs=[-1, 1, -1, 1, -1, 1]),
}


# ----------------------------------------------------------------------------- trajectories


def joint_limits(p: Profile) -> tuple[np.ndarray, np.ndarray]:
    """Joint-angle limits worked out here from range, sign and offset."""
    lo = np.array([(j.servo.range[0] - j.offset) / j.sign for j in p.joints])
    hi = np.array([(j.servo.range[1] - j.offset) / j.sign for j in p.joints])
    return np.minimum(lo, hi), np.maximum(lo, hi)


def gait_wave(p: Profile, frames: int) -> np.ndarray:
    lo, hi = joint_limits(p)
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    t = np.arange(frames)[:, None] / 20.0
    phase = np.arange(len(p.joints))[None, :] * 0.9
    return mid + 0.9 * half * np.sin(2 * math.pi * 0.7 * t + phase)


def gait_ends(p: Profile, frames: int) -> np.ndarray:
    """Every joint visits both exact ends of its range and its middle, holding some frames."""
    lo, hi = joint_limits(p)
    pattern = [lo, lo, (lo + hi) / 2, hi, hi, hi, (lo + hi) / 2]
    return np.array([pattern[k % len(pattern)] for k in range(frames)])


def gait_random(p: Profile, frames: int) -> np.ndarray:
    lo, hi = joint_limits(p)
    rng = np.random.default_rng(7)
    return lo + (hi - lo) * rng.random((frames, len(p.joints)))


GAITS = {"wave": gait_wave, "ends": gait_ends, "random": gait_random}


def make_traj(p: Profile, angles: np.ndarray, rate: float = 20.0) -> Trajectory:
    t = np.arange(angles.shape[0]) / rate
    joints = tuple(JointInfo(j.name, j.axis) for j in p.joints)
    return Trajectory(t, angles, joints, rate, Provenance("test-gait", "0123456789abcdef", p.name, "fedcba9876543210"))


# ----------------------------------------------------------------------------- units -> angles


def unit_line(p: Profile, unit: str) -> list[tuple[float, float, float, float]]:
    """Per joint (servo angle a0, a1, units u0, u1) of the straight line, from the protocol notes."""
    out = []
    for j in p.joints:
        a0, a1 = j.servo.range
        if unit in ("us", "qus"):
            k = 4.0 if unit == "qus" else 1.0
            out.append((a0, a1, k * j.servo.pulse[0], k * j.servo.pulse[1]))
        elif unit == "ssc":
            opt = p.controller.options.get("ssc_pulse")
            if opt is None:
                out.append((a0, a1, 0.0, 254.0))
            else:
                p0, p254 = (float(str(v).split()[0]) for v in opt)
                w0, w1 = j.servo.pulse
                out.append((a0, a1, (w0 - p0) / (p254 - p0) * 254, (w1 - p0) / (p254 - p0) * 254))
        else:
            c, per = j.servo.ticks.centre, j.servo.ticks.per_turn
            out.append((a0, a1, c + a0 * per / (2 * math.pi), c + a1 * per / (2 * math.pi)))
    return out


def units_to_angles(units: np.ndarray, p: Profile, unit: str) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles and the angle per unit, per joint."""
    q = np.zeros(units.shape)
    step = np.zeros(units.shape[1])
    for k, ((a0, a1, u0, u1), joint) in enumerate(zip(unit_line(p, unit), p.joints, strict=True)):
        servo_angle = a0 + (units[:, k] - u0) * (a1 - a0) / (u1 - u0)
        q[:, k] = (servo_angle - joint.offset) / joint.sign
        step[k] = abs((a1 - a0) / (u1 - u0))
    return q, step


def assert_round_trip(units: np.ndarray, p: Profile, unit: str, angles: np.ndarray) -> None:
    assert units.shape == angles.shape
    q, step = units_to_angles(units.astype(float), p, unit)
    err = np.abs(q - angles)
    lo, hi = joint_limits(p)
    near_end = (np.abs(angles - lo) < step) | (np.abs(angles - hi) < step)
    allowed = np.where(near_end, step, 0.5 * step) + 1e-9
    worst = np.unravel_index(np.argmax(err - allowed), err.shape)
    assert (err <= allowed).all(), f"frame {worst[0]} joint {worst[1]}: error {err[worst]} > {allowed[worst]}"
    # exact at both ends: a joint at the end of its range decodes to that end within float noise
    # whenever that end is a whole unit
    for k, ((a0, a1, u0, u1), joint) in enumerate(zip(unit_line(p, unit), p.joints, strict=True)):
        for a, u in ((a0, u0), (a1, u1)):
            end_angle = (a - joint.offset) / joint.sign
            at_end = np.abs(angles[:, k] - end_angle) < 1e-12
            if at_end.any() and abs(u - round(u)) < 1e-9:
                assert np.allclose(q[at_end, k], end_angle, atol=1e-9)


# ----------------------------------------------------------------------------- decoders


def crc7_ref(message: bytes) -> int:
    """Maestro CRC-7 by polynomial long division: x^7 + x^3 + 1, bits LSB first, result reflected."""
    rem = 0
    for bit in [(b >> k) & 1 for b in message for k in range(8)] + [0] * 7:
        rem = (rem << 1) | bit
        if rem & 0x80:
            rem ^= 0x89
    return int(f"{rem:07b}"[::-1], 2)


def crc16_ref(data: bytes) -> int:
    """CRC-16, polynomial 0x8005, MSB first, bit by bit."""
    crc = 0
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def test_reference_checksums_agree_with_the_manuals():
    assert crc7_ref(bytes.fromhex("83 01")) == 0x17  # Maestro guide, section 5.d
    assert crc16_ref(b"123456789") == 0xFEE8  # CRC-16/UMTS check value


def frames_by_channel(profile: Profile, updates: list[dict[int, int]]) -> np.ndarray:
    chans = list(profile.controller.channels)
    return np.array([[frame[c] for c in chans] for frame in updates])


def decode_maestro(data: bytes, p: Profile, pololu: bool) -> np.ndarray:
    crc, n = p.controller.crc, len(p.joints)
    frames, current, i = [], {}, 0
    while i < len(data):
        start = i
        if pololu:
            assert data[i] == 0xAA and data[i + 1] == p.controller.device
            i += 2
            cmd = data[i] | 0x80
        else:
            cmd = data[i]
        i += 1
        if cmd == 0x84:
            ch, lo, hi = data[i:i + 3]
            i += 3
            pairs = [(ch, lo | hi << 7)]
        elif cmd == 0x9F:
            count, first = data[i:i + 2]
            body = data[i + 2:i + 2 + 2 * count]
            i += 2 + 2 * count
            pairs = [(first + k, body[2 * k] | body[2 * k + 1] << 7) for k in range(count)]
            assert count >= 2
            assert (p.controller.model or "").startswith("mini")
        else:
            raise AssertionError(f"unexpected Maestro command {cmd:#x} at byte {start}")
        if crc:
            assert data[i] == crc7_ref(data[start:i]), f"bad CRC-7 at byte {i}"
            i += 1
        for ch, value in pairs:
            assert ch not in current, "a channel set twice in one frame"
            current[ch] = value
        if len(current) == n:
            frames.append(current)
            current = {}
    assert not current
    return frames_by_channel(p, frames)


def decode_mini_ssc(data: bytes, p: Profile) -> np.ndarray:
    n = len(p.joints)
    assert len(data) % (3 * n) == 0
    triples = [data[k:k + 3] for k in range(0, len(data), 3)]
    assert all(t[0] == 0xFF and t[1] < 255 and t[2] < 255 for t in triples)
    frames = [{t[1]: t[2] for t in triples[f:f + n]} for f in range(0, len(triples), n)]
    return frames_by_channel(p, frames)


def decode_ssc32(data: bytes, p: Profile, period_ms: int) -> np.ndarray:
    lines = data.split(b"\r")
    assert lines[-1] == b""
    frames = []
    for line in lines[:-1]:
        m = re.fullmatch(rb"((?:#\d+P\d+)+)T(\d+)", line)
        assert m, line
        assert int(m.group(2)) == period_ms
        frames.append({int(c): int(v) for c, v in re.findall(rb"#(\d+)P(\d+)", m.group(1))})
    return frames_by_channel(p, frames)


def decode_dxl2(data: bytes, p: Profile) -> np.ndarray:
    frames, i = [], 0
    while i < len(data):
        assert data[i:i + 4] == b"\xff\xff\xfd\x00" and data[i + 4] == 0xFE
        length = data[i + 5] | data[i + 6] << 8
        packet = data[i:i + 7 + length]
        assert crc16_ref(packet[:-2]) == packet[-2] | packet[-1] << 8
        body = packet[7:-2].replace(b"\xff\xff\xfd\xfd", b"\xff\xff\xfd")
        assert body[0] == 0x83 and body[1:5] == bytes([116, 0, 4, 0])
        items = body[5:]
        assert len(items) % 5 == 0
        frames.append({items[k]: int.from_bytes(items[k + 1:k + 5], "little", signed=True)
                       for k in range(0, len(items), 5)})
        i += 7 + length
    return frames_by_channel(p, frames)


def decode_dxl1(data: bytes, p: Profile) -> np.ndarray:
    frames, i = [], 0
    while i < len(data):
        assert data[i:i + 3] == b"\xff\xff\xfe"
        length = data[i + 3]
        packet = data[i:i + 4 + length]
        assert packet[-1] == (255 - sum(packet[2:-1]) % 256)
        assert packet[4:7] == bytes([0x83, 30, 2])
        items = packet[7:-1]
        frames.append({items[k]: items[k + 1] | items[k + 2] << 8 for k in range(0, len(items), 3)})
        i += 4 + length
    return frames_by_channel(p, frames)


def decode_lx16a(data: bytes, p: Profile, period_ms: int) -> np.ndarray:
    n = len(p.joints)
    packets = [data[k:k + 10] for k in range(0, len(data), 10)]
    frames = []
    for f in range(0, len(packets), n):
        frame = {}
        for pk in packets[f:f + n]:
            assert pk[:2] == b"\x55\x55" and pk[3] == 7 and pk[4] == 1
            assert pk[9] == (255 - sum(pk[2:9]) % 256)
            assert int.from_bytes(pk[7:9], "little") == period_ms
            frame[pk[2]] = int.from_bytes(pk[5:7], "little")
        frames.append(frame)
    return frames_by_channel(p, frames)


def run_maestro_script(text: str) -> tuple[dict[int, dict[int, int]], dict[int, int], list[str]]:
    """A small interpreter of the Maestro script language (the subset a sequence needs).

    Returns ({time ms: channel targets when time moves on}, {channel: speed}, executed commands)."""
    tokens = [t.lower() for line in text.splitlines() for t in line.split("#", 1)[0].split()]
    subs, main, k = {}, [], 0
    while k < len(tokens):
        if tokens[k] == "sub":
            end = tokens.index("return", k)
            subs[tokens[k + 1]] = tokens[k + 2:end]
            k = end + 1
        else:
            main.append(tokens[k])
            k += 1
    stack, targets, speeds, timeline, time_ms, seen = [], {}, {}, {}, 0, []

    def run(code: list[str]) -> bool:
        nonlocal time_ms
        pc = 0
        loops = []
        while pc < len(code):
            tok = code[pc]
            seen.append(tok)
            if tok.isdigit():
                stack.append(int(tok))
            elif tok == "servo":
                ch = stack.pop()
                targets[ch] = stack.pop()
            elif tok == "speed":
                ch = stack.pop()
                speeds[ch] = stack.pop()
            elif tok == "delay":
                timeline[time_ms] = dict(targets)
                time_ms += stack.pop()
            elif tok == "get_moving_state":
                stack.append(0)  # the simulated servos arrive at once
            elif tok == "begin":
                loops.append(pc)
            elif tok == "while":
                if stack.pop() == 0:
                    depth = 0
                    while not (code[pc] == "repeat" and depth == 0):
                        pc += 1
                        depth += code[pc] == "begin"
                        depth -= code[pc] == "repeat" and depth > 0
                    loops.pop()
            elif tok == "repeat":
                pc = loops[-1]
            elif tok == "quit":
                return True
            elif tok in subs:
                if run(subs[tok]):
                    return True
            else:
                raise AssertionError(f"unknown token {tok!r}")
            pc += 1
        return False

    assert run(main), "the script must end with quit"
    assert not stack, "values left on the stack"
    return timeline, speeds, seen


def decode_maestro_script(data: bytes, p: Profile, traj: Trajectory) -> np.ndarray:
    timeline, speeds, _ = run_maestro_script(data.decode("ascii"))
    stamps = [int(math.floor(1000 * (t - traj.time[0]) + 0.5)) for t in traj.time]
    assert sorted(timeline) == stamps, "frames are not at their (drift-free) times"
    for j, ch in zip(p.joints, p.controller.channels, strict=True):  # each speed limit covers max_speed:
        # ceil(rad/s * qus/rad * 10 ms)
        qus_per_rad = 4 * (j.servo.pulse[1] - j.servo.pulse[0]) / (j.servo.range[1] - j.servo.range[0])
        assert speeds[ch] == math.ceil(j.servo.max_speed * qus_per_rad / 100 - 1e-9)
    return frames_by_channel(p, [timeline[s] for s in stamps])


def decode_arduino(data: bytes, p: Profile, traj: Trajectory) -> np.ndarray:
    text = data.decode("ascii")
    pins = [int(v) for v in re.search(r"gaitc_pins\[GAITC_JOINTS\] = \{([^}]*)\}", text).group(1).split(",")]
    assert pins == list(range(2, 2 + len(p.joints)))  # the default pins skip the serial pins 0 and 1
    assert int(re.search(r"#define GAITC_PERIOD_US (\d+)UL", text).group(1)) == round(1e6 / traj.rate)
    table = re.search(r"gaitc_frames\[GAITC_FRAMES\]\[GAITC_JOINTS\] PROGMEM = \{(.*?)\};", text, re.S).group(1)
    rows = re.findall(r"\{([^}]*)\}", table)
    assert int(re.search(r"#define GAITC_FRAMES (\d+)UL", text).group(1)) == len(rows)
    return np.array([[int(v) for v in row.split(",")] for row in rows])


# ----------------------------------------------------------------------------- the matrix

CASES = {
    "maestro": (["rc8", "rc6-gaps", "micro5"], "qus", lambda d, p, t: decode_maestro(d, p, False)),
    "pololu": (["rc8", "rc6-gaps", "micro5"], "qus", lambda d, p, t: decode_maestro(d, p, True)),
    "mini-ssc": (["rc8", "ssc-opt"], "ssc", lambda d, p, t: decode_mini_ssc(d, p)),
    "ssc32": (["rc8", "rc6-gaps"], "us", lambda d, p, t: decode_ssc32(d, p, round(1000 / t.rate))),
    "dynamixel2": (["dxl-x"], "ticks", lambda d, p, t: decode_dxl2(d, p)),
    "dynamixel1": (["ax12"], "ticks", lambda d, p, t: decode_dxl1(d, p)),
    "lx16a": (["lx16a"], "ticks", lambda d, p, t: decode_lx16a(d, p, round(1000 / t.rate))),
    "maestro-script": (["rc8", "rc6-gaps", "micro5"], "qus", decode_maestro_script),
    "arduino": (["rc8", "rc6-gaps"], "us", decode_arduino),
}
MATRIX = [(target, prof, gait) for target, (profs, _, _) in CASES.items() for prof in profs for gait in GAITS]


@pytest.mark.parametrize(("target", "profile_name", "gait"), MATRIX)
def test_round_trip(target: str, profile_name: str, gait: str) -> None:
    p = PROFILES[profile_name]
    frames = 40 if profile_name == "micro5" else 90
    angles = GAITS[gait](p, frames)
    traj = make_traj(p, angles)
    _, unit, decode = CASES[target]
    t = get_target(target)
    assert t.unit == unit
    data = t.render(traj, p)
    units = decode(data, p, traj)
    assert_round_trip(units, p, unit, angles)
    if t.kind == "wire":
        assert len(data) == frames * t.bytes_per_frame(p) or target == "ssc32"
        assert np.array_equal(t.to_units(angles, p), units)


# built-in gaits on built-in profiles (the lead's compiler and profile loader)
BUILTIN = [
    ("maestro", "traveling-wave", "chen2007-spatial"),
    ("mini-ssc", "curved-rolling", "chen2007-spatial"),
    ("ssc32", "sidewinding", "chen2007-spatial"),
    ("maestro-script", "traveling-wave", "chen2007-spatial"),
    ("arduino", "flapping", "chen2007-planar"),
    ("dynamixel2", "sidewinding", "dynamixel-x-snake"),
    ("dynamixel2", "serpentine", "dynamixel-x-snake"),
]


@pytest.mark.parametrize(("target", "gait", "profile_name"), BUILTIN)
def test_round_trip_builtin(target: str, gait: str, profile_name: str) -> None:
    from gaitc.gait.compiler import compile_gait

    traj, p = compile_gait(gait, profile_name)
    if target in ("maestro", "pololu"):
        p = replace(p, controller=replace(p.controller, model="mini12"))
    _, unit, decode = CASES[target]
    units = decode(get_target(target).render(traj, p), p, traj)
    assert_round_trip(units, p, unit, traj.angles)


def test_maestro_uses_set_multiple_targets_only_on_mini_and_only_for_runs():
    data = get_target("maestro").encode_frame(np.full(6, 6000), PROFILES["rc6-gaps"])
    # channels 0 | 2 3 4 | 9 10 -> 84 0, 9F 3 2, 9F 2 9, each with a CRC byte
    assert [data[0], data[5], data[5 + 10]] == [0x84, 0x9F, 0x9F]
    assert get_target("maestro").bytes_per_frame(PROFILES["rc6-gaps"]) == (4 + 1) + (3 + 6 + 1) + (3 + 4 + 1)
    micro = get_target("maestro").encode_frame(np.full(5, 6000), PROFILES["micro5"])
    assert micro[::4] == b"\x84" * 5


def test_maestro_script_goes_home_at_the_end_when_the_profile_says_so():
    p = PROFILES["rc8"]
    p = replace(p, controller=replace(p.controller, end="home"))
    traj = make_traj(p, gait_wave(p, 20))
    timeline, _, seen = run_maestro_script(get_target("maestro-script").render(traj, p).decode())
    last = timeline[max(timeline)]
    # home is joint angle 0: servo angle = offset; 1500 us + offset * 1000 us / 90 deg, in qus
    for j, ch in zip(p.joints, p.controller.channels, strict=True):
        assert last[ch] == math.floor(4 * (1500 + j.offset / DEG * 1000 / 90) + 0.5)
    assert seen.count("get_moving_state") >= 2
