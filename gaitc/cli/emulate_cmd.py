"""``gaitc emulate``: a virtual servo controller on a pseudo-terminal (a protocol decoder).

It prints the pty's path first (``{"port": ...}`` with ``--json``), then decodes every byte a host
sends as the real controller would, checks every target against the profile's servo ranges, answers
where the device answers, and when it stops (Ctrl-C, SIGTERM, SIGHUP, SIGQUIT, ``--frames``, ``--seconds`` or a
``close`` fault) writes the record (``--record``) and a summary. A clean stop exits 0; the summary
says whether anything was wrong (checksum errors, malformed packets, out-of-range targets).
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import click

from gaitc.cli.common import ENVIRONMENT, ListingOption, Names, Quantity, environment_default
from gaitc.cli.completion_cmd import profiles, wire_protocols

MAX_SECONDS = 1e6  # s (11.6 days): beyond this, leave --seconds out and stop it with Ctrl-C
_COUNT = re.compile(r"\d+(:\w+)?")  # the N[:CODE] of a fault, written as a word of its own


def decoded_protocols() -> list[str]:
    """The wire protocols of the registry that the virtual controller has a decoder for."""
    from gaitc.emulate.controller import PROTOCOLS

    return [name for name in wire_protocols() if name in PROTOCOLS]


class _FaultCommand(click.Command):
    """``--fault SPEC`` as one word (``error-after=100``, ``'error-after 100'``) or, as the docs write
    it, two: ``--fault error-after 100``; the count after a ``-after`` joins its option's value."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        return super().parse_args(ctx, join_fault_counts(args))


def join_fault_counts(args: list[str]) -> list[str]:
    """``[..., "--fault", "error-after", "100", ...]`` -> ``[..., "--fault", "error-after 100", ...]``
    (also ``--fault=error-after 100``); nothing else changes."""
    out: list[str] = []
    i = 0
    while i < len(args):
        arg = args[i]
        if arg == "--":
            return out + args[i:]
        value_at = i + 1 if arg == "--fault" else i if arg.startswith("--fault=") else None
        if value_at is not None and value_at + 1 < len(args) and args[value_at].lower().endswith("-after") \
                and _COUNT.fullmatch(args[value_at + 1]):
            out += [*args[i:value_at], f"{args[value_at]} {args[value_at + 1]}"]
            i = value_at + 2
            continue
        out.append(arg)
        i += 1
    return out


@click.command("emulate", cls=_FaultCommand)
@click.option("--protocol", "protocol", required=True, type=Names(decoded_protocols), metavar="P",
              cls=ListingOption, listing=decoded_protocols, help="Wire protocol to decode: {}.")
@click.option("--profile", "-p", metavar="P", envvar=ENVIRONMENT["profile"], callback=environment_default,
              shell_complete=profiles,
              help="Robot profile whose servo ranges every target is checked against (and whose "
                   "channels, bus IDs, Maestro model, device number and CRC setting are used).")
@click.option("--record", "record", type=click.Path(dir_okay=False, path_type=Path), metavar="FILE",
              help="Write every target received (time_s, channel, value, frame) to FILE (.csv or .json).")
@click.option("--json", "as_json", is_flag=True, help="Print the port and the summary as JSON lines.")
@click.option("--frames", type=click.IntRange(min=1), metavar="N", help="Stop after N whole frames.")
@click.option("--seconds", type=Quantity("time"), metavar="S", help="Stop after S seconds (at most 1e6).")
@click.option("--fault", "faults", multiple=True, metavar="SPEC",
              help="Misbehave for tests: error-after N[:CODE], close-after N, stall, stall-after N, "
                   "silent, zeros (every kind takes -after N; repeatable).")
@click.option("--link", type=click.Path(dir_okay=False, path_type=Path), metavar="PATH",
              help="Also make a symlink to the pty at PATH (removed when the emulator stops).")
@click.option("--model", type=click.Choice(["micro6", "mini12", "mini18", "mini24"]),
              help="Maestro model (default: the profile's, else mini24).")
def command(protocol: str, profile: str | None, record: Path | None, as_json: bool, frames: int | None,
            seconds: float | None, faults: tuple[str, ...], link: Path | None, model: str | None) -> None:
    """It decodes the wire as the device would and runs until Ctrl-C. Point `gaitc stream --port` (or
    any serial program) at the path it prints. Units in the record: maestro/pololu quarter-microseconds,
    mini-ssc 0-254, ssc32 microseconds, dynamixel/lx16a ticks.
    """
    from gaitc.emulate.controller import Fault, VirtualController
    from gaitc.emulate.record import write_record
    from gaitc.emulate.server import serve, stop_signals
    from gaitc.errors import InputError

    prof = None
    if profile is not None:
        from gaitc.files.profile import load_profile

        prof = load_profile(profile)
    if seconds is not None and not 0 < seconds <= MAX_SECONDS:
        raise InputError(f"--seconds: must be more than 0 s and at most {MAX_SECONDS:g} s, got {seconds:g} s")
    if record is not None:
        from gaitc.files.fileio import check_output

        check_output(record)
    controller = VirtualController(protocol, prof, faults=tuple(Fault.parse(f) for f in faults), model=model)

    def ready(path: str) -> None:
        if as_json:
            click.echo(json.dumps({"port": path, "protocol": protocol,
                                   "profile": prof.name if prof else None}))
        else:
            click.echo(path)
            from gaitc.cli.output import printable

            where = f" (servo ranges of {printable(prof.name)})" if prof else " (no --profile: ranges not checked)"
            click.echo(f"gaitc emulate: virtual {protocol} controller on {path}{where}; Ctrl-C to stop",
                       err=True)
        sys.stdout.flush()

    with stop_signals() as stop:  # a late signal must not cut the record or the summary short
        session = serve(controller, on_ready=ready, frames=frames, seconds=seconds, link=link, stop=stop)
        summary = {"port": session.port, "stopped_by": session.stopped_by,
                   "seconds": round(session.seconds, 3), "replies_dropped": session.replies_dropped,
                   **controller.summary()}
        if record is not None:
            write_record(controller, record, summary)
            summary["record"] = str(record)
        if as_json:
            click.echo(json.dumps(summary))
        else:
            _print_summary(summary)


def _print_summary(s: dict) -> None:
    from gaitc.cli.tables import print_table

    keys = ("stopped_by", "seconds", "bytes", "packets", "frames", "targets", "checksum_errors", "malformed",
            "protocol_errors", "rejected", "out_of_range", "ignored", "replies", "record")
    rows = [(k.replace("_", " "), s[k]) for k in keys if k in s]
    if "goal_while_torque_off" in s:
        rows.append(("goals while torque off", s["goal_while_torque_off"]))
    print_table(f"gaitc emulate: {s['protocol']} on {s['port']}", ["item", "value"], rows)
    for e in s["out_of_range_examples"][:5]:
        click.echo(f"out of range: t={e['time_s']} s channel {e['channel']} value {e['value']} "
                   f"(allowed {e['allowed']}): {e['detail']}", err=True)
    for e in s["errors"][:5]:
        click.echo(f"{e['error']}: t={e['time_s']} s {e['detail']} [{e['bytes'][:60]}]", err=True)
