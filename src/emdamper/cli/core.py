"""Frequency-domain commands: ``report``, ``show``, ``features``, ``response``, ``bode``."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from emdamper.cli.common import (
    Progress,
    add_frequencies,
    add_law,
    check_new_file,
    emit,
    frequencies,
    number,
)
from emdamper.comparison import FORMATS, compare, json_number
from emdamper.device import Device
from emdamper.frequency import response
from emdamper.io import (
    check_output_directory,
    device_to_toml,
    load_device,
    write_bytes,
    write_files,
)
from emdamper.io.responses import response_to_csv, response_to_json
from emdamper.network import CLOSURES, QUANTITIES
from emdamper.parameters import FIELDS
from emdamper.plotting import bode, figure_bytes
from emdamper.report import build_report

__all__ = ["register"]


def _show(device: Device, fmt: str) -> str:
    if fmt == "toml":
        return device_to_toml(device)
    lumped = device.parameters.as_dict()
    rotary = device.rotary
    if fmt == "json":
        data: dict[str, object] = {
            "name": device.name,
            "description": device.description,
            "parameters": {k: json_number(float(v)) for k, v in lumped.items()},
        }
        if rotary is not None:
            data["rotary"] = {k: json_number(float(v)) for k, v in vars(rotary).items()}
        return json.dumps(data, indent=2) + "\n"
    lines = [device.name, *([device.description] if device.description else [])]
    if rotary is not None:
        units = {
            "J_out": "kg m^2",
            "Gamma_out": "N m s/rad",
            "tau": "m/rad",
            "m_linear": "kg",
            "c_linear": "N s/m",
        }
        lines.append("rotary inputs:")
        lines += [f"  {k:<10} {getattr(rotary, k):>14.6g}  {u}" for k, u in units.items()]
        lines.append("derived lumped parameters:")
    else:
        lines.append("lumped parameters:")
    lines += [f"  {k:<10} {float(v):>14.6g}  {FIELDS[k][0]}" for k, v in lumped.items()]
    return "\n".join(lines) + "\n"


def _response_text(device: Device, args: argparse.Namespace) -> str:
    r = response(device.parameters, args.quantity, frequencies(args), args.c_a, args.closure)
    if args.format == "json":
        header = {
            "device": device.name,
            "quantity": r.quantity,
            "unit": r.unit,
            "c_a": r.c_a,
            "closure": r.closure,
        }
        return response_to_json(r.frequency_hz, r.response, r.phase_deg, header)
    return response_to_csv(r.frequency_hz, r.response, r.phase_deg)


def _bode(args: argparse.Namespace) -> None:
    devices = [load_device(d) for d in args.devices]
    output = check_new_file(args.output, args.force, (".png", ".svg", ".pdf"))
    f = frequencies(args)
    gains = args.c_a if args.quantity == "c_t" else [0.0]
    curves, labels = [], []
    for device in devices:
        for c_a in gains:
            curves.append(response(device.parameters, args.quantity, f, c_a, args.closure))
            labels.append(device.name if len(gains) == 1 else f"{device.name}, c_a = {c_a:g} N s/m")
    fmt = output.suffix.lower().lstrip(".")
    write_bytes(output, figure_bytes(bode(curves, labels).figure, fmt), args.force)


def _report(args: argparse.Namespace) -> None:
    devices = [load_device(d) for d in args.device]
    output = check_output_directory(args.output, args.force)
    progress = Progress("report")
    rendered = build_report(devices, closure=args.closure, progress=progress.message)
    progress.close()
    write_files(output, rendered.files, args.force)
    sys.stdout.write(rendered.comparison.to_table())
    sys.stdout.write(
        f"report written to {output}/ ({len(rendered.files)} files, open index.html)\n"
    )


def _features(args: argparse.Namespace) -> None:
    devices = [load_device(d) for d in args.devices]
    sys.stdout.write(compare(devices, args.c_a, args.closure).render(args.format))


def register(sub: Any) -> None:
    """Add report, show, features, response and bode to the command line.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommands of the ``emdamper`` parser.

    """
    p = sub.add_parser(
        "report", help="the paper's analysis of the two prototypes: figures, tables, index.html"
    )
    p.add_argument(
        "--output",
        default="emdamper-report",
        metavar="DIR",
        help="output directory (default emdamper-report)",
    )
    p.add_argument("--force", action="store_true", help="write into a non-empty directory")
    p.add_argument(
        "--device",
        nargs="+",
        metavar="DEVICE",
        default=["eha", "rot"],
        help="devices to analyse (default eha rot)",
    )
    p.add_argument(
        "--closure",
        choices=CLOSURES,
        default="free-end",
        help="damping-law closure of the c_t figures",
    )
    p.set_defaults(handler=_report)

    p = sub.add_parser("show", help="a device's parameters with units")
    p.add_argument("device", metavar="DEVICE")
    p.add_argument("--format", choices=("table", "json", "toml"), default="table")
    p.set_defaults(
        handler=lambda args: sys.stdout.write(_show(load_device(args.device), args.format))
    )

    p = sub.add_parser("features", help="dynamic features of one or more devices")
    p.add_argument("devices", nargs="+", metavar="DEVICE")
    add_law(p)
    p.add_argument("--format", choices=FORMATS, default="table")
    p.set_defaults(handler=_features)

    p = sub.add_parser("response", help="a frequency response as CSV or JSON")
    p.add_argument("device", metavar="DEVICE")
    p.add_argument("--quantity", choices=QUANTITIES, required=True)
    add_law(p)
    add_frequencies(p)
    p.add_argument("--format", choices=("csv", "json"), default="csv")
    p.add_argument("--output", metavar="FILE", help="write to FILE instead of standard output")
    p.add_argument("--force", action="store_true", help="overwrite FILE")
    p.set_defaults(handler=lambda args: emit(_response_text(load_device(args.device), args), args))

    p = sub.add_parser("bode", help="a Bode plot of devices and c_a values to an image file")
    p.add_argument("devices", nargs="+", metavar="DEVICE")
    p.add_argument("--quantity", choices=(*QUANTITIES, "F/v"), required=True)
    p.add_argument(
        "--c-a",
        type=number,
        nargs="+",
        default=[0.0],
        metavar="X",
        help="c_a values [N s/m] (c_t only)",
    )
    p.add_argument("--closure", choices=CLOSURES, default="free-end")
    add_frequencies(p)
    p.add_argument(
        "--output", required=True, metavar="FILE", help="image file (.png, .svg or .pdf)"
    )
    p.add_argument("--force", action="store_true", help="overwrite FILE")
    p.set_defaults(handler=_bode)
