"""``gaitc ports``: the serial ports of this machine (pyserial's list_ports), as a table or JSON."""

from __future__ import annotations

import json

import click


def list_ports() -> list[dict]:
    """One dict per port: device, description, hardware id, USB VID:PID, serial number, maker."""
    from serial.tools import list_ports as lp

    out = []
    for p in sorted(lp.comports(), key=lambda p: p.device):
        usb = f"{p.vid:04X}:{p.pid:04X}" if p.vid is not None and p.pid is not None else ""
        out.append({
            "device": p.device,
            "description": p.description if p.description not in (None, "n/a") else "",
            "hwid": p.hwid if p.hwid not in (None, "n/a") else "",
            "usb": usb,
            "serial_number": p.serial_number or "",
            "manufacturer": p.manufacturer or "",
        })
    return out


@click.command("ports")
@click.option("--json", "as_json", is_flag=True, help="Print the ports as a JSON list.")
def command(as_json: bool) -> None:
    """A table of device, description, USB VID:PID, serial number, maker and hardware ID (pyserial)."""
    ports = list_ports()
    if as_json:
        click.echo(json.dumps(ports))
        return
    if not ports:
        click.echo("no serial ports found (a USB adapter shows up here once plugged in; `gaitc emulate` "
                   "makes a virtual one)", err=True)
        return
    from gaitc.cli.tables import print_table

    print_table("serial ports", ["device", "description", "usb", "serial", "manufacturer", "hwid"],
                [(p["device"], p["description"], p["usb"], p["serial_number"], p["manufacturer"], p["hwid"])
                 for p in ports])
