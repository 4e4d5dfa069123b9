"""Peak memory of `gaitc check`, beside the model gaitc.files.limits refuses oversized gaits by.

    python benchmarks/check_memory.py [--quick]

Runs `gaitc check` in a fresh process at two durations per body (both many check blocks long) and
prints the peak RSS of each, the measured bytes per sample (the slope between the two: what the
blocked check keeps per sample, gaitc.check.blocked) beside the model's slope, and the model's
whole figure (``limits.check_bytes``: kept bytes plus one block's work) beside the longer run's peak
less the process's start (``python -c "import numpy"``). The model must not be below the
measurement by much: a gait it accepts must fit in ``limits.MAX_CHECK_BYTES``.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gaitc.files import limits  # noqa: E402
from gaitc.files.profile import load_profile  # noqa: E402


def _body(base: str, links: int, planar: bool, folder: Path) -> Path:
    """A copy of built-in profile ``base`` with ``links`` links (ssc32: up to 32 channels)."""
    text = (ROOT / "profiles" / f"{base}.yaml").read_text(encoding="utf-8")
    n = links - 1
    axes = ["pitch"] * n if planar else [("pitch", "yaw")[i % 2] for i in range(n)]
    text = re.sub(r"count: \d+", f"count: {links}", text)
    text = re.sub(r"axes: \[.*\]", f"axes: [{', '.join(axes)}]", text)
    text = re.sub(r"channels: \[.*\]", f"channels: [{', '.join(str(i) for i in range(n))}]", text)
    text = re.sub(r"offset: \[.*\]", f"offset: [{', '.join(['0deg'] * n)}]", text)
    text = re.sub(r"sign: \[.*\]", f"sign: [{', '.join(['1'] * n)}]", text)
    text = re.sub(r"home: \[.*\]", f"home: [{', '.join(['0'] * n)}]", text)
    text = re.sub(r"protocol: \S+", "protocol: ssc32", text).replace("  model: mini18\n", "")
    path = folder / f"{base}-{links}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def _peak_rss(args: list[str]) -> float:
    """Peak RSS (bytes) of one `gaitc` run in a child process (ru_maxrss of a fresh child each time)."""
    code = ("import resource, subprocess, sys; subprocess.run(sys.argv[1:], capture_output=True); "
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code, sys.executable, "-m", "gaitc", *args],
                         capture_output=True, text=True, check=True)
    return float(out.stdout.strip()) * 1024


def main() -> None:
    quick = "--quick" in sys.argv
    cases = [("flapping", "chen2007-spatial", 9, False), ("sim16-wave", "chen2007-sim16", 16, True),
             ("flapping", "chen2007-spatial", 17, False), ("sim16-wave", "chen2007-sim16", 32, True)]
    if quick:
        cases = cases[:2]
    rate = 100
    base_code = "import resource, subprocess, sys; subprocess.run([sys.executable, '-c', 'import numpy'])"
    base = float(subprocess.run([sys.executable, "-c", base_code + "; print(resource.getrusage("
                                 "resource.RUSAGE_CHILDREN).ru_maxrss)"], capture_output=True, text=True,
                                check=True).stdout.strip()) * 1024
    print("| body | links | measured B/sample | model B/sample | peak - start MB | model MB | model / measured |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for gait, body, links, planar in cases:
            path = _body(body, links, planar, Path(tmp))
            prof = load_profile(path)
            short, long = (200, 800) if links <= 16 else (40, 160)
            rss = [_peak_rss(["check", gait, "--profile", str(path), "--rate", str(rate), "--duration", str(d)])
                   for d in (short, long)]
            n_short, n_long = short * rate + 1, long * rate + 1
            measured = (rss[1] - rss[0]) / (n_long - n_short)
            grown = limits.check_bytes(n_long, prof, rate) - limits.check_bytes(n_short, prof, rate)
            model = grown / (n_long - n_short)
            whole = limits.check_bytes(n_long, prof, rate)
            kind = "planar" if planar else "spatial"
            print(f"| {kind} ({body}) | {links} | {measured:,.0f} | {model:,.0f} | {(rss[1] - base) / 2**20:,.0f} | "
                  f"{whole / 2**20:,.0f} | {whole / max(rss[1] - base, 1.0):.2f} |")
    print(f"\nlimits: {limits.MAX_SAMPLES:,} samples, {limits.MAX_CHECK_BYTES / 2**30:g} GiB of check memory")


if __name__ == "__main__":
    main()
