"""`gaitc emulate` as a process: it prints its pty, stops on a signal or a limit, and writes its record
whole. The host side here is plain pyserial writing reference bytes, not gaitc's encoders."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import serial
from click.testing import CliRunner

from gaitc.emulate.record import read_record

pytestmark = pytest.mark.skipif(not hasattr(os, "openpty"), reason="needs pseudo-terminals")

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}

READ_BOUND = 20.0  # s: a generous bound on a reply (a read returns as soon as the bytes are there)
FRAME = bytes.fromhex("84 00 70 2E 84 01 20 1F 84 02 40 3E 84 03 70 2E 84 04 70 2E 84 05 70 2E 84 06 70 2E "
                      "84 07 70 2E")  # 8 x Set Target: 6000, 4000, 8000, 6000, ...


def _start(*args: str) -> tuple[subprocess.Popen, dict]:
    proc = subprocess.Popen([sys.executable, "-m", "gaitc", "emulate", "--json", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=ENV)
    hello = json.loads(proc.stdout.readline())
    return proc, hello


def _finish(proc: subprocess.Popen) -> dict:
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 0, err
    assert "Traceback" not in err
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_record_on_signal(tmp_path: Path, sig: signal.Signals) -> None:
    record = tmp_path / "rec.csv"
    proc, hello = _start("--protocol", "maestro", "--profile", "chen2007-spatial", "--record", str(record))
    port = serial.serial_for_url(hello["port"], baudrate=115200, timeout=READ_BOUND)
    port.write(FRAME * 3)
    port.write(b"\xa1")
    assert port.read(2) == b"\x00\x00"  # Get Errors: nothing wrong
    port.close()
    proc.send_signal(sig)
    summary = _finish(proc)
    assert summary["stopped_by"] == sig.name
    assert (summary["frames"], summary["targets"], summary["out_of_range"]) == (3, 24, 0)
    rows = read_record(record)
    assert [(c, v) for _, c, v, _ in rows[:3]] == [(0, 6000), (1, 4000), (2, 8000)]
    assert [f for _, _, _, f in rows] == [k // 8 for k in range(24)]
    times = [t for t, *_ in rows]
    assert times == sorted(times) and times[0] > 0
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_frames_limit_and_json_record(tmp_path: Path) -> None:
    record = tmp_path / "rec.json"
    proc, hello = _start("--protocol", "mini-ssc", "--frames", "2", "--record", str(record),
                         "--profile", "chen2007-spatial")
    port = serial.serial_for_url(hello["port"], baudrate=9600)
    frame = b"".join(bytes([0xFF, ch, 127]) for ch in range(8))
    port.write(frame * 2)
    summary = _finish(proc)
    port.close()
    assert summary["stopped_by"] == "frames limit (2)"
    doc = json.loads(record.read_text())
    assert doc["format"] == "gaitc-emulate-record/1" and len(doc["events"]) == 16


def test_link(tmp_path: Path) -> None:
    link = tmp_path / "ttyGAITC"
    proc, hello = _start("--protocol", "dynamixel2", "--link", str(link))
    assert os.readlink(link) == hello["port"]  # made before the port is announced
    proc.send_signal(signal.SIGHUP)  # any stop signal is a clean stop
    summary = _finish(proc)
    assert summary["stopped_by"] == "SIGHUP"
    assert not link.exists() and not link.is_symlink()


def test_seconds_limit() -> None:
    t0 = time.monotonic()
    proc, _ = _start("--protocol", "dynamixel2", "--seconds", "0.3")
    summary = _finish(proc)
    assert summary["stopped_by"] == "time limit (0.3 s)"
    assert summary["seconds"] >= 0.3 and time.monotonic() - t0 >= 0.3


def test_malformed_input_is_counted_not_fatal(tmp_path: Path) -> None:
    proc, hello = _start("--protocol", "dynamixel2", "--profile", "dynamixel-x-snake")
    port = serial.serial_for_url(hello["port"], baudrate=1_000_000, timeout=READ_BOUND)
    port.write(b"\x00\x13garbage")
    ping_bad_crc = bytes.fromhex("FF FF FD 00 01 03 00 01 19 4F")
    port.write(ping_bad_crc)
    reply = port.read(11)
    port.write(bytes.fromhex("FF FF FD 00 01 03 00 01 19 4E"))  # a good ping is still answered
    good = port.read(14)
    port.close()
    proc.send_signal(signal.SIGTERM)
    summary = _finish(proc)
    assert reply[8] == 0x03  # status error 3: CRC error
    assert good[:9] == bytes.fromhex("FF FF FD 00 01 07 00 55 00")
    assert summary["checksum_errors"] == 1 and summary["malformed"] >= 1


def test_bad_fault_is_bad_input() -> None:
    from gaitc.cli import cli

    res = CliRunner().invoke(cli, ["emulate", "--protocol", "maestro", "--fault", "explode"],
                             standalone_mode=False)
    assert "unknown fault" in str(res.exception)


def test_ports_table(monkeypatch) -> None:
    from serial.tools import list_ports, list_ports_common

    from gaitc.cli import cli

    a = list_ports_common.ListPortInfo("/dev/ttyUSB1", skip_link_detection=True)
    a.vid, a.pid, a.serial_number, a.manufacturer, a.description = 0x0403, 0x6001, "A1B2", "FTDI", "FT232R"
    b = list_ports_common.ListPortInfo("/dev/ttyACM0", skip_link_detection=True)
    b.vid, b.pid, b.description = 0x1FFB, 0x008B, "Pololu Mini Maestro 12-Channel USB Servo Controller"
    monkeypatch.setattr(list_ports, "comports", lambda *args, **kwargs: [a, b])
    res = CliRunner().invoke(cli, ["ports", "--json"])
    rows = json.loads(res.output)
    assert [r["device"] for r in rows] == ["/dev/ttyACM0", "/dev/ttyUSB1"]
    assert rows[1]["usb"] == "0403:6001" and rows[1]["manufacturer"] == "FTDI"
    res = CliRunner().invoke(cli, ["ports"])
    assert "Pololu Mini Maestro" in res.output and "1FFB:008B" in res.output
