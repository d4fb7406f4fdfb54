"""The ``emdamper`` command line: a thin front end over the library.

Every subcommand returns an exit code: 0 on success, 2 on bad input (one line
on stderr, no traceback, nothing written). DEVICE is a preset name (``eha``,
``rot``, any case) or the path of a TOML device file (:mod:`emdamper.io`).
Each module fronts one part of the library: :mod:`emdamper.cli.core` the
device core (``report``, ``show``, ``features``, ``response``, ``bode``),
:mod:`emdamper.cli.simulation`, :mod:`emdamper.cli.vehicle` and
:mod:`emdamper.cli.identification` the wings of those names.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from emdamper._version import __version__
from emdamper.cli import core, identification, simulation, vehicle
from emdamper.cli.common import Parser
from emdamper.errors import InputError

__all__ = ["main"]


def _parser() -> Parser:
    parser = Parser(prog="emdamper", description="Dynamics of electromagnetic shock absorbers.")
    parser.add_argument("--version", action="version", version=f"emdamper {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    core.register(sub)
    simulation.register(sub)
    vehicle.register(sub)
    identification.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        The exit code: 0 on success, 2 on bad input (one line on stderr).

    """
    try:
        args = _parser().parse_args(argv)
        args.handler(args)
        return 0
    except InputError as error:
        message = str(error).splitlines()[0] if str(error) else "invalid input"
        prefix = "" if message.startswith("emdamper") else "emdamper: "
        sys.stderr.write(f"{prefix}{message}\n")
        return 2
    except BrokenPipeError:
        return 0
