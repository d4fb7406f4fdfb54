"""The main job: ``report``, the paper's analysis reproduced.

A module of its own: the report loads the control and vehicle wings, which
no other command of the device core needs at start-up.
"""

from __future__ import annotations

import argparse
import sys

from emdamper.cli.common import DEVICE_HELP, Parser, Progress, examples, note
from emdamper.io import check_output_directory, load_device, write_files
from emdamper.network import CLOSURES
from emdamper.report import build_report

__all__ = ["arguments"]


def _report(args: argparse.Namespace) -> None:
    devices = [load_device(d) for d in args.device]
    output = check_output_directory(args.output, args.force)
    progress = Progress("report", args.quiet)
    rendered = build_report(devices, closure=args.closure, progress=progress.message)
    progress.close()
    write_files(output, rendered.files, args.force)
    sys.stdout.write(rendered.comparison.to_table())
    note(args, f"report written to {output}/ ({len(rendered.files)} files, open index.html)")


def _report_arguments(p: Parser) -> None:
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
        help=f"devices to analyse: {DEVICE_HELP} (default eha rot)",
    )
    p.add_argument(
        "--closure",
        choices=CLOSURES,
        default="free-end",
        help="damping-law closure of the c_t figures (default free-end)",
    )
    p.set_defaults(handler=_report)
    p.epilog = examples("emdamper report --output my-report", "emdamper report --device eha")


def arguments(command: str, parser: Parser) -> None:
    """Add the arguments and the handler of ``report``.

    Parameters
    ----------
    command : str
        ``report``.
    parser : Parser
        The command's parser.

    """
    _report_arguments(parser)
