"""``gaitc export-urdf PROFILE -o FILE``: the profile's chain as URDF (gaitc.sim.urdf)."""

from __future__ import annotations

import click

from gaitc.cli.completion_cmd import profiles


@click.command("export-urdf")
@click.argument("profile", shell_complete=profiles)
@click.option("-o", "--output", required=True, metavar="FILE", help="Where to write the URDF (.urdf).")
def command(profile: str, output: str) -> None:
    """The URDF holds its links, joints and servo limits. PROFILE is a profile file or a built-in name
    (`gaitc list profiles`)."""
    from gaitc.cli.output import printable
    from gaitc.files.fileio import check_output, write_atomic
    from gaitc.files.profile import load_profile
    from gaitc.sim.urdf import build_urdf

    prof = load_profile(profile)
    check_output(output)
    text = build_urdf(prof)
    write_atomic(output, text.encode())
    click.echo(f"wrote {output}: URDF of {printable(prof.name)} ({len(prof.links)} links, "
               f"{len(prof.joints)} joints)", err=True)
