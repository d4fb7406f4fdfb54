"""Frequency-domain commands: ``show``, ``features``, ``response``, ``bode``."""

from __future__ import annotations

import argparse
import sys

from emdamper.cli.common import (
    Default,
    Parser,
    add_device,
    add_frequencies,
    add_law,
    check_format_output,
    check_new_file,
    emit,
    examples,
    frequencies,
    note,
    number,
    refuse_given,
)
from emdamper.comparison import FORMATS, compare, json_number, json_text
from emdamper.device import Device
from emdamper.frequency import response
from emdamper.io import (
    device_to_toml,
    load_device,
    write_bytes,
)
from emdamper.io.responses import response_to_csv, response_to_json
from emdamper.network import CLOSURES, QUANTITIES
from emdamper.parameters import FIELDS
from emdamper.plotting import bode, figure_bytes

__all__ = ["arguments"]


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
        return json_text(data)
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
    _refuse_law_unless_c_t(args)
    check_format_output(args)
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


def _refuse_law_unless_c_t(args: argparse.Namespace) -> None:
    if args.quantity != "c_t":
        refuse_given(
            args,
            {"c_a": "--c-a", "closure": "--closure"},
            f"--quantity {args.quantity} does not depend on the damping law (only c_t does)",
        )


def _bode(args: argparse.Namespace) -> None:
    _refuse_law_unless_c_t(args)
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
    count = f"{len(curves)} curve{'s' if len(curves) > 1 else ''}"
    note(args, f"Bode plot of {args.quantity} ({count}) written to {output}")


def _features(args: argparse.Namespace) -> None:
    devices = [load_device(d) for d in args.devices]
    sys.stdout.write(compare(devices, args.c_a, args.closure).render(args.format))


def _show_arguments(p: Parser) -> None:
    add_device(p)
    p.add_argument(
        "--format",
        choices=("table", "json", "toml"),
        default="table",
        help="table (default), JSON, or a device file to start one's own from (toml)",
    )
    p.set_defaults(
        handler=lambda args: sys.stdout.write(_show(load_device(args.device), args.format))
    )
    p.epilog = examples("emdamper show rot", "emdamper show eha --format toml > my-eha.toml")


def _features_arguments(p: Parser) -> None:
    add_device(p, several=True)
    add_law(p)
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="table",
        help="table (default), Markdown, CSV or JSON",
    )
    p.set_defaults(handler=_features)
    p.epilog = examples("emdamper features eha rot", "emdamper features rot --c-a 2000")


def _response_arguments(p: Parser) -> None:
    add_device(p)
    p.add_argument(
        "--quantity",
        choices=QUANTITIES,
        required=True,
        help="H_a = F/F_a [-], H_v [N s/m] (no law), c_t = -F/v [N s/m] under the law",
    )
    add_law(p)
    add_frequencies(p)
    p.add_argument("--format", choices=("csv", "json"), default="csv", help="CSV (default) or JSON")
    p.add_argument("--output", metavar="FILE", help="write to FILE instead of standard output")
    p.add_argument("--force", action="store_true", help="overwrite FILE")
    p.set_defaults(
        handler=lambda args: emit(
            _response_text(load_device(args.device), args), args, f"{args.quantity} response"
        )
    )
    p.epilog = examples(
        "emdamper response rot --quantity H_v --points 50",
        "emdamper response eha --quantity c_t --c-a 2000 --format json --output eha-ct.json",
    )


def _bode_arguments(p: Parser) -> None:
    add_device(p, several=True)
    p.add_argument(
        "--quantity",
        choices=(*QUANTITIES, "F/v"),
        required=True,
        help="H_a, H_v, c_t (under each --c-a) or F/v = -H_v",
    )
    p.add_argument(
        "--c-a",
        type=number,
        nargs="+",
        default=Default([0.0]),
        metavar="X",
        help="c_a values [N s/m] (c_t only)",
    )
    p.add_argument(
        "--closure",
        choices=CLOSURES,
        default=Default("free-end"),
        help="speed the damping law feeds back (default free-end)",
    )
    add_frequencies(p)
    p.add_argument(
        "--output", required=True, metavar="FILE", help="image file (.png, .svg or .pdf)"
    )
    p.add_argument("--force", action="store_true", help="overwrite FILE")
    p.set_defaults(handler=_bode)
    p.epilog = examples(
        "emdamper bode eha rot --quantity H_v --output hv.png",
        "emdamper bode rot --quantity c_t --c-a 500 2000 8000 --output rot-ct.svg",
    )


_ARGUMENTS = {
    "show": _show_arguments,
    "features": _features_arguments,
    "response": _response_arguments,
    "bode": _bode_arguments,
}


def arguments(command: str, parser: Parser) -> None:
    """Add the arguments and the handler of one of this module's commands.

    Parameters
    ----------
    command : str
        ``show``, ``features``, ``response`` or ``bode``.
    parser : Parser
        The command's parser.

    """
    _ARGUMENTS[command](parser)
