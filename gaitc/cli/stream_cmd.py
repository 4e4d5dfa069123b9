"""``gaitc stream``: a gait or sequence, live, to a serial servo controller.

Order of work: load -> refuse a rate the line cannot carry -> check (exit 1 on a violation unless
--force) -> plan and encode every frame -> open the port -> torque on (bus servos) -> slow move to
the first frame -> frames on absolute deadlines -> end state -> summary. A stop signal (SIGINT,
SIGTERM, SIGHUP, SIGQUIT), a vanished port, a write timeout or a controller error end on the stop
state and exit 128 + the signal's number (130 for Ctrl-C) or 3; a signal before the port is open
ends at once (nothing was sent) with the same exit code.
"""

from __future__ import annotations

import json
import sys

import click

from gaitc.cli.common import (
    ENVIRONMENT,
    GaitOptions,
    ListingOption,
    Quantity,
    environment_default,
    gait_argument,
    gait_options,
    profile_option,
)
from gaitc.cli.completion_cmd import ports, protocols, wire_protocols
from gaitc.stream.transport import BAUD_RANGE, MAX_WRITE_TIMEOUT


@click.command("stream")
@gait_argument
@click.option("--port", metavar="PORT", envvar=ENVIRONMENT["port"], callback=environment_default,
              shell_complete=ports, help="Serial port or pyserial URL: /dev/ttyUSB0, COM3, a "
              "`gaitc emulate` pty, loop://, socket://HOST:PORT, spy://PORT (default: $GAITC_PORT). Required "
              "unless --dry-run.")
@profile_option
@click.option("--protocol", metavar="X", shell_complete=protocols, cls=ListingOption, listing=wire_protocols,
              help="Wire protocol (default: the profile's): {}.")
@click.option("--baud", type=click.IntRange(*BAUD_RANGE), metavar="N",
              help=f"Baud rate, {BAUD_RANGE[0]} to {BAUD_RANGE[1]:,} (default: the profile's).")
@gait_options
@click.option("--loop", "loops", type=click.IntRange(min=1), default=1, show_default=True, metavar="N",
              help="Play the sequence N times (joined by a slow move when its end and start differ).")
@click.option("--dry-run", is_flag=True, help="Do everything (check, encode, time the frames) but open no port.")
@click.option("--verify", is_flag=True, help="Read the controller's error report while streaming "
              "(Maestro Get Errors, Dynamixel status packets) and stop on any error.")
@click.option("--force", is_flag=True, help="Stream even if the check fails (angles are still clamped to "
              "each servo's range).")
@click.option("--write-timeout", type=Quantity("time"), default=1.0, show_default=True, metavar="S",
              help=f"A write that takes longer than this ends the stream (exit 3); at most {MAX_WRITE_TIMEOUT:g} s.")
@click.option("--realtime", is_flag=True, help="Ask the OS for real-time scheduling of the timing loop "
              "(SCHED_FIFO; needs root or CAP_SYS_NICE): less jitter on a busy machine.")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as one JSON object.")
@click.pass_context
def command(ctx: click.Context, gait: str, port: str | None, profile: str | None, protocol: str | None,
            baud: int | None, gait_opts: GaitOptions, loops: int, dry_run: bool, verify: bool, force: bool,
            write_timeout: float, realtime: bool, as_json: bool) -> None:
    """Frames go out on absolute deadlines from a monotonic clock. Before the first frame the robot moves
    slowly from home (bus servos: from where they are) to the start pose; at the end it holds the last
    pose or goes home slowly, per the profile. Exit codes: 0 done, 1 check failed or rate too high for
    the line, 2 bad input, 3 port or controller failure, 130 Ctrl-C (SIGINT), 143 SIGTERM, 129 SIGHUP,
    131 SIGQUIT.
    """
    from gaitc.stream.signals import Abort, Interrupts, exit_code

    with Interrupts() as interrupts:
        try:
            _stream(ctx, interrupts, gait, port, profile, protocol, baud, gait_opts, loops, dry_run, verify,
                    force, write_timeout, realtime, as_json)
        except Abort as exc:  # a stop signal before the port was open: nothing was sent, nothing to stop
            interrupts.settle()
            message = f"interrupted ({exc.signal}) before streaming began; nothing was sent"
            if as_json:
                click.echo(json.dumps({"ok": False, "outcome": "interrupted", "message": message,
                                       "signal": exc.signal, "frames_sent": 0}))
            else:
                click.echo(f"gaitc: stream stopped: {message}; 0 frames sent", err=True)
            ctx.exit(exit_code(exc.signal))


def _stream(ctx: click.Context, interrupts, gait: str, port: str | None, profile: str | None,
            protocol: str | None, baud: int | None, gait_opts: GaitOptions, loops: int, dry_run: bool,
            verify: bool, force: bool, write_timeout: float, realtime: bool, as_json: bool) -> None:
    """The stream command's work, with the stop signals already handled (``interrupts``)."""
    from gaitc.cli.output import warn
    from gaitc.errors import ExitCode, InputError
    from gaitc.stream import session
    from gaitc.stream.transport import NullTransport, check_baud, check_write_timeout, open_port

    if not dry_run and not port:
        raise InputError("--port is required (or --dry-run to stream to nowhere)")
    check_write_timeout(write_timeout)
    traj, prof = gait_opts.load(gait, profile)
    if traj.meta.get("profile_mismatch"):  # another robot's calibration and limits on this one
        if not force:
            raise InputError(f"not streamed: {traj.meta['profile_mismatch']}: streaming a sequence with another "
                             "robot's calibration can drive the servos anywhere; give the profile it was "
                             "compiled for, or pass --force (nothing was sent)")
        warn(f"--force: STREAMING WITH --profile {profile}, NOT THE ROBOT THE SEQUENCE WAS COMPILED FOR")
    sprof = session.stream_profile(prof, protocol=protocol, baud=baud, rate=traj.rate)
    check_baud(sprof.controller.baud, "--baud" if baud is not None else f"profile {prof.name}: controller.baud")
    session.wire_target(sprof)
    if verify and not session.supported(sprof.controller.protocol):
        _note(f"--verify: {sprof.controller.protocol} has no error read-back; streaming without it")
    # the line budget first: a rate the line cannot carry is refused before anything else
    session.check_line_budget(sprof, traj.rate, verify)
    report = _check(traj, sprof, gait_opts.environment(traj), force, as_json)
    plan = session.build_plan(traj, sprof, loops=loops, force=force)
    if force and report is not None and not report.ok:
        warn(f"--force: STREAMING A SEQUENCE THAT FAILS THE CHECK ({len(report.errors)} violation(s)); "
             f"angles are clamped to each servo's range ({plan.clamped} sample(s) clamped)")
    # (a port was required above unless --dry-run)
    transport = NullTransport() if dry_run or port is None else open_port(port, sprof.controller.baud,
                                                                          write_timeout=write_timeout)
    interrupts.arm(transport.cancel_write)  # from here a signal stops safely, a blocked write at once
    scheduling = None
    if realtime:
        from gaitc.stream.schedule import try_realtime

        scheduling = try_realtime()
        _note(scheduling)
    where = "nowhere (dry run)" if dry_run else port
    from gaitc.cli.output import printable

    description = f"{printable(traj.provenance.gait or 'sequence')} -> {where}"
    from gaitc.cli.progress import StreamBar

    progress = StreamBar(len(plan.frames), plan.rate, description)
    try:
        result = session.run_stream(plan, transport, verify=verify, progress=progress, stop=interrupts,
                                    dry_run=dry_run)
    finally:
        interrupts.settle()
        transport.close()
    summary = result.summary
    summary["scheduling"] = scheduling or "normal"
    if report is not None:
        summary["check"] = {"ok": report.ok, "errors": len(report.errors), "warnings": len(report.warnings)}
    if as_json:
        click.echo(json.dumps(summary, default=float))
    else:
        _print_summary(summary)
    if result.exit_code != ExitCode.OK:
        if not as_json:
            click.echo(f"gaitc: stream stopped: {result.message}; {summary['frames_sent']} of "
                       f"{summary['frames_planned']} frames sent", err=True)
        ctx.exit(result.exit_code)


def _note(message: str) -> None:
    click.echo(f"gaitc: {message}", err=True)


def _check(traj, prof, env, force: bool, as_json: bool):
    """Run the checks for the wire (on ``env``: --friction, else the gait's floor); exit 1 on a
    violation unless ``force``."""
    from gaitc.check import run_checks
    from gaitc.cli.check_render import render_findings
    from gaitc.errors import ExitCode

    report = run_checks(traj, prof, env, purpose="wire")
    if report.ok:
        return report
    render_findings(report)
    if not force:
        click.echo(f"gaitc: not streamed: the check found {len(report.errors)} violation(s); fix the gait "
                   "or pass --force (nothing was sent)", err=True)
        if as_json:
            click.echo(json.dumps({"ok": False, "outcome": "check-failed", "frames_sent": 0,
                                   "check": report.summary()}, default=float))
        sys.exit(int(ExitCode.VIOLATION))
    return report


def _queries(s: dict) -> str:
    """The verify queries as counted (``other_bytes`` is their bytes on the line)."""
    n = (s.get("verify") or {}).get("queries", 0)
    return f"{n} verify {'query' if n == 1 else 'queries'}"


def _print_summary(s: dict) -> None:
    from gaitc.cli.tables import print_table

    jit = s["jitter_ms"]

    def ms(v: float | None) -> str:
        return "-" if v is None else f"{v:.3f} ms"

    rate = s["achieved_rate_hz"]
    rows = [
        ("outcome", s["message"]),
        ("port", f"{s['port']} ({s['protocol']} at {s['baud']} baud, {s['bytes_per_frame']} B/frame, "
                 f"{100 * s['line_use']:.0f}% of the line)"),
        ("frames sent", f"{s['frames_sent']} of {s['frames_planned']} (approach {s['approach_frames']}, "
                        f"sequence {s['gait_frames_sent']} of {s['gait_frames']}, end {s['end_frames']}, "
                        f"stop {s['stop_frames_sent']})"),
        ("rate", f"{'-' if rate is None else f'{rate:.3f}'} Hz achieved of {s['rate_hz']:g} Hz"),
        ("jitter", f"p50 {ms(jit['p50'])}, p99 {ms(jit['p99'])}, max {ms(jit['max'])}"),
        ("late / skipped", f"{s['late_frames']} / {s['skipped_frames']}"),
        ("bytes", f"{s['bytes']:,}" + (f" (+{s['other_bytes']:,} bytes of {_queries(s)})" if s["other_bytes"] else "")),
        ("start / end", f"from {s['start_from']}; end: {s['end']}"
                        + (f"; torque left {s['torque_after']}" if s["torque_after"] else "")),
    ]
    if s.get("verify"):
        v = s["verify"]
        rows.append(("verify", f"{_queries(s)} ({s['other_bytes']:,} bytes), {v['replies']} replies"
                     if v["supported"] else "not available for this protocol"))
    if s["forced"]:
        rows.append(("FORCED", f"check failed; {s['clamped_samples']} sample(s) clamped to range"))
    print_table("gaitc stream", ["item", "value"], rows)
