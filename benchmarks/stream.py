"""Streaming benchmark: `gaitc stream` into `gaitc emulate` over a real pseudo-terminal.

    python benchmarks/stream.py                 # 60 s per timing run (about 6.5 minutes in all)
    python benchmarks/stream.py --seconds 10    # shorter

1. Timing: the chapter's 8-servo robot (chen2007-spatial, its traveling wave) at 50 Hz and 200 Hz.
   The Mini SSC II at 9600 baud carries at most 40 frames/s of 8 servos, so these runs use the
   Maestro compact protocol at 115200 baud (8 x Set Target = 32 bytes a frame). Printed: achieved
   rate, jitter (send time minus deadline) p50 / p99 / max, late and skipped frames; and what the
   emulator received (frames, out-of-range targets, decode errors).
   Targets: p99 jitter < 1 ms and no late frames at 50 Hz on an idle machine. Both runs are
   repeated with ``--realtime`` (SCHED_FIFO where the OS permits), which matters on a busy one.
2. Line-rate limit: the same robot at the highest rate the line carries: Mini SSC at 9600 baud
   (24 B a frame: 40 Hz) and Maestro at 115200 baud (32 B: 360 Hz). Printed: the achieved fraction
   of that limit, measured twice: from the streamer's own send times, and from the bytes the
   emulator received over the time it received them. Target: >= 95 %.

   What this measures, honestly: a pseudo-terminal has no baud rate, so bytes are not paced by a
   UART here. The figure says whether gaitc's encoder + scheduler + write path can *produce* the
   line's full frame rate on time; on a real serial port the driver paces the bytes and a write
   blocks if the stream asked for more than the line carries (which `gaitc stream` refuses anyway).
3. Headroom: encoding time per frame, and how many bytes per second the unpaced write path pushes
   into the pty, as a multiple of the 115200-baud line.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
PROFILE = "chen2007-spatial"


def cpu_times() -> tuple[float, float] | None:
    """(idle, total) jiffies of all CPUs from /proc/stat (Linux), to say how busy the machine was."""
    try:
        fields = [float(x) for x in Path("/proc/stat").read_text().split("\n")[0].split()[1:]]
    except (OSError, ValueError):
        return None
    return fields[3] + fields[4], sum(fields)


def idle_since(start: tuple[float, float] | None) -> str:
    now = cpu_times()
    if start is None or now is None or now[1] <= start[1]:
        return "machine idle: unknown"
    return f"machine idle {100 * (now[0] - start[0]) / (now[1] - start[1]):.0f} % of the time"


def emulator(protocol: str) -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen([sys.executable, "-m", "gaitc", "emulate", "--protocol", protocol, "--profile",
                             PROFILE, "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=ENV)
    return proc, json.loads(proc.stdout.readline())["port"]


def stop(proc: subprocess.Popen) -> dict:
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    if proc.returncode:
        raise SystemExit(f"emulator failed: {err}")
    return json.loads(out.strip().splitlines()[-1])


def stream(gait: str, protocol: str, baud: int, rate: float, seconds: float,
           realtime: bool = False) -> tuple[dict, dict]:
    emu, port = emulator(protocol)
    res = subprocess.run([sys.executable, "-m", "gaitc", "stream", gait, "--profile", PROFILE, "--protocol",
                          protocol, "--baud", str(baud), "--rate", f"{rate:g}", "--duration", f"{seconds:g}",
                          "--port", port, "--json", *(["--realtime"] if realtime else [])],
                         capture_output=True, text=True, env=ENV)
    received = stop(emu)
    if res.returncode:
        raise SystemExit(f"stream failed (exit {res.returncode}): {res.stderr[-2000:]}")
    return json.loads(res.stdout), received


def received_rate(summary: dict, frames: int) -> float | None:
    first, last = summary["first_target_s"], summary["last_target_s"]
    if first is None or last is None or last <= first:
        return None
    return (frames - 1) / (last - first)


def timing_run(gait: str, rate: float, seconds: float, realtime: bool = False) -> dict:
    before = cpu_times()
    sent, got = stream(gait, "maestro", 115200, rate, seconds, realtime)
    jit = sent["jitter_ms"]
    mode = "RT" if realtime and sent["scheduling"].startswith("real-time") else "  "
    print(f"  {rate:5.0f} Hz {mode} achieved {sent['achieved_rate_hz']:9.4f} Hz   jitter p50 {jit['p50']:7.3f} ms  "
          f"p99 {jit['p99']:7.3f} ms  max {jit['max']:7.3f} ms   late {sent['late_frames']:4d}  "
          f"skipped {sent['skipped_frames']:3d}   | emulator: {got['frames']} frames, "
          f"{got['out_of_range']} out of range, {got['checksum_errors'] + got['malformed']} decode errors; "
          f"{idle_since(before)}")
    ok = jit["p99"] < 1.0 and sent["late_frames"] == 0
    return {"rate": rate, "p99_ms": jit["p99"], "max_ms": jit["max"], "late": sent["late_frames"],
            "meets_target": ok}


def line_run(gait: str, protocol: str, baud: int, frame_bytes: int, seconds: float) -> dict:
    limit = baud / 10 / frame_bytes
    rate = int(limit * 1000) / 1000  # the highest rate the budget check lets through
    sent, got = stream(gait, protocol, baud, rate, seconds)
    achieved = sent["achieved_rate_hz"] / limit
    at_emulator = received_rate(got, got["frames"])
    bytes_rate = got["bytes"] / (got["last_target_s"] - got["first_target_s"])
    print(f"  {protocol:8s} at {baud:6d} baud: limit {limit:8.3f} frames/s ({frame_bytes} B)   "
          f"achieved {100 * achieved:6.2f} % (sender)   {100 * (at_emulator or 0) / limit:6.2f} % "
          f"(received: {bytes_rate:,.0f} B/s of {baud / 10:,.0f})   late {sent['late_frames']}, "
          f"skipped {sent['skipped_frames']}")
    return {"protocol": protocol, "fraction": achieved, "meets_target": achieved >= 0.95}


def headroom() -> None:
    import numpy as np

    from gaitc.gait.compiler import compile_gait
    from gaitc.stream import session
    from gaitc.stream.transport import open_port

    traj, prof = compile_gait("traveling-wave", PROFILE, rate=200.0, duration=10.0)
    prof = session.stream_profile(prof, protocol="maestro", baud=115200, rate=200.0)
    t0 = time.perf_counter()
    plan = session.build_plan(traj, prof)
    per_frame = (time.perf_counter() - t0) / len(plan.frames)
    emu, port = emulator("maestro")
    line = open_port(port, 115200)
    data = plan.frames
    t0 = time.perf_counter()
    sent = 0
    while time.perf_counter() - t0 < 2.0:
        for frame in data[:200]:
            line.write(frame)
            sent += len(frame)
    span = time.perf_counter() - t0
    line.close()
    got = stop(emu)
    print(f"  planning + encoding: {per_frame * 1e6:.1f} us per frame ({len(plan.frames)} frames, units "
          f"{np.asarray(plan.units).shape})")
    print(f"  unpaced writes into the pty: {sent / span:,.0f} B/s = {sent / span / 11520:.0f} x the "
          f"115200-baud line (emulator decoded {got['targets']:,} targets, "
          f"{got['checksum_errors'] + got['malformed'] + got['protocol_errors']} errors)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=60.0, help="length of each timing run (default 60)")
    ap.add_argument("--gait", default="serpentine", help="built-in gait or gait file (default: %(default)s)")
    ap.add_argument("--no-realtime", action="store_true", help="skip the --realtime runs")
    args = ap.parse_args()
    seconds = max(args.seconds, 5.0)  # the gait's ramps need a few seconds
    print(f"gaitc stream benchmark: {args.gait} on {PROFILE} (8 servos), {seconds:g} s per run, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
    print("1. timing (Maestro compact at 115200 baud, 32 B a frame)")
    results = [timing_run(args.gait, rate, seconds) for rate in (50.0, 200.0)]
    if not args.no_realtime:
        print("   the same with --realtime (SCHED_FIFO, where permitted):")
        results += [timing_run(args.gait, rate, seconds, realtime=True) for rate in (50.0, 200.0)]
    print("2. at the line-rate limit")
    lines = [line_run(args.gait, "mini-ssc", 9600, 24, seconds), line_run(args.gait, "maestro", 115200, 32, seconds)]
    print("3. headroom")
    headroom()
    fifty = results[0]
    print(f"targets: 50 Hz p99 {fifty['p99_ms']:.3f} ms (< 1 ms) and {fifty['late']} late frames (0): "
          f"{'met' if fifty['meets_target'] else 'NOT met'}; line-rate fractions "
          + ", ".join(f"{r['protocol']} {100 * r['fraction']:.2f} %" for r in lines)
          + f" (>= 95 %): {'met' if all(r['meets_target'] for r in lines) else 'NOT met'}")


if __name__ == "__main__":
    main()
