"""The ``emdamper`` command line: a thin front end over the library.

Every subcommand returns an exit code: 0 on success, 2 on bad input (one line
on stderr, no traceback, nothing written). DEVICE is a preset name (``eha``,
``rot``, any case) or the path of a TOML device file (:mod:`emdamper.io`).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from emdamper import __version__
from emdamper.comparison import FORMATS, compare, json_number
from emdamper.device import Device
from emdamper.errors import InputError
from emdamper.frequency import frequency_grid, response
from emdamper.io import device_to_toml, load_device, write_bytes, write_files, write_text
from emdamper.network import CLOSURES, QUANTITIES
from emdamper.parameters import FIELDS

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    """An argparse parser whose usage errors are one line and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InputError(f"{self.prog}: {message}")


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def _add_device_range(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--c-a",
        type=_float,
        default=0.0,
        metavar="X",
        help="damping-law gain c_a [N s/m] (default 0)",
    )
    parser.add_argument(
        "--closure",
        choices=CLOSURES,
        default="free-end",
        help="speed the damping law feeds back (default free-end)",
    )


def _add_frequencies(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--f-min", type=_float, default=0.1, metavar="F", help="lowest frequency [Hz] (default 0.1)"
    )
    parser.add_argument(
        "--f-max",
        type=_float,
        default=1000.0,
        metavar="F",
        help="highest frequency [Hz] (default 1000)",
    )
    parser.add_argument(
        "--points",
        type=int,
        default=500,
        metavar="N",
        help="number of log-spaced frequencies (default 500)",
    )
    parser.add_argument(
        "--frequencies",
        type=_float,
        nargs="+",
        metavar="F",
        help="explicit frequencies [Hz] instead of a range",
    )


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="emdamper", description="Dynamics of electromagnetic shock absorbers.")
    parser.add_argument("--version", action="version", version=f"emdamper {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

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

    p = sub.add_parser("show", help="a device's parameters with units")
    p.add_argument("device", metavar="DEVICE")
    p.add_argument("--format", choices=("table", "json", "toml"), default="table")

    p = sub.add_parser("features", help="dynamic features of one or more devices")
    p.add_argument("devices", nargs="+", metavar="DEVICE")
    _add_device_range(p)
    p.add_argument("--format", choices=FORMATS, default="table")

    p = sub.add_parser("response", help="a frequency response as CSV or JSON")
    p.add_argument("device", metavar="DEVICE")
    p.add_argument("--quantity", choices=QUANTITIES, required=True)
    _add_device_range(p)
    _add_frequencies(p)
    p.add_argument("--format", choices=("csv", "json"), default="csv")
    p.add_argument("--output", metavar="FILE", help="write to FILE instead of standard output")
    p.add_argument("--force", action="store_true", help="overwrite FILE")

    p = sub.add_parser("bode", help="a Bode plot of devices and c_a values to an image file")
    p.add_argument("devices", nargs="+", metavar="DEVICE")
    p.add_argument("--quantity", choices=(*QUANTITIES, "F/v"), required=True)
    p.add_argument(
        "--c-a",
        type=_float,
        nargs="+",
        default=[0.0],
        metavar="X",
        help="c_a values [N s/m] (c_t only)",
    )
    p.add_argument("--closure", choices=CLOSURES, default="free-end")
    _add_frequencies(p)
    p.add_argument(
        "--output", required=True, metavar="FILE", help="image file (.png, .svg or .pdf)"
    )
    p.add_argument("--force", action="store_true", help="overwrite FILE")
    return parser


def _frequencies(args: argparse.Namespace) -> np.ndarray:
    if args.frequencies is not None:
        return np.asarray(args.frequencies, dtype=float)
    return frequency_grid(args.f_min, args.f_max, args.points)


def _emit(text: str, args: argparse.Namespace) -> None:
    if getattr(args, "output", None):
        write_text(args.output, text, args.force)
    else:
        sys.stdout.write(text)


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
    r = response(device.parameters, args.quantity, _frequencies(args), args.c_a, args.closure)
    if args.format == "json":
        data = {"device": device.name, **r.as_dict()}
        return json.dumps(data) + "\n"
    rows = [
        f"{f!r},{z.real!r},{z.imag!r},{m!r},{p!r}"
        for f, z, m, p in zip(
            r.frequency_hz.tolist(),
            r.response.tolist(),
            r.magnitude.tolist(),
            r.phase_deg.tolist(),
            strict=True,
        )
    ]
    return "\n".join(["frequency_hz,real,imag,magnitude,phase_deg", *rows]) + "\n"


def _bode(devices: list[Device], args: argparse.Namespace) -> None:
    from emdamper.plotting import bode, figure_bytes

    output = Path(args.output)
    fmt = output.suffix.lower().lstrip(".")
    if fmt not in ("png", "svg", "pdf"):
        raise InputError(f"--output {args.output!r}: the file must end in .png, .svg or .pdf")
    if output.exists() and not args.force:
        raise InputError(f"{args.output!r} exists; use --force to overwrite it")
    f = _frequencies(args)
    gains = args.c_a if args.quantity == "c_t" else [0.0]
    curves, labels = [], []
    for device in devices:
        for c_a in gains:
            curves.append(response(device.parameters, args.quantity, f, c_a, args.closure))
            labels.append(device.name if len(gains) == 1 else f"{device.name}, c_a = {c_a:g} N s/m")
    write_bytes(output, figure_bytes(bode(curves, labels).figure, fmt), args.force)


def _progress(message: str) -> None:
    sys.stderr.write(f"\r\033[K{message}")
    sys.stderr.flush()


def _run(args: argparse.Namespace) -> int:
    if args.command == "report":
        from emdamper.report import build_report

        devices = [load_device(d) for d in args.device]
        output = Path(args.output)
        if output.is_dir() and any(output.iterdir()) and not args.force:
            raise InputError(
                f"output directory {args.output!r} is not empty; use --force to write into it"
            )
        # Progress goes to stderr, and only on a terminal: scripts see none.
        progress = _progress if sys.stderr.isatty() else None
        rendered = build_report(devices, closure=args.closure, progress=progress)
        if progress is not None:
            sys.stderr.write("\r\033[K")
        write_files(output, rendered.files, args.force)
        sys.stdout.write(rendered.comparison.to_table())
        sys.stdout.write(
            f"report written to {output}/ ({len(rendered.files)} files, open index.html)\n"
        )
    elif args.command == "show":
        sys.stdout.write(_show(load_device(args.device), args.format))
    elif args.command == "features":
        devices = [load_device(d) for d in args.devices]
        sys.stdout.write(compare(devices, args.c_a, args.closure).render(args.format))
    elif args.command == "response":
        _emit(_response_text(load_device(args.device), args), args)
    elif args.command == "bode":
        _bode([load_device(d) for d in args.devices], args)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code (0 success, 2 bad input).

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; ``sys.argv[1:]`` by default.

    """
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
        return _run(args)
    except InputError as error:
        message = str(error).splitlines()[0] if str(error) else "invalid input"
        prefix = "" if message.startswith("emdamper") else "emdamper: "
        sys.stderr.write(f"{prefix}{message}\n")
        return 2
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    raise SystemExit(main())
