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

import argparse
import importlib
import signal
import sys
import threading
import traceback
from collections.abc import Sequence

from emdamper._version import __version__
from emdamper.cli.common import Parser
from emdamper.errors import InputError

__all__ = ["COMMANDS", "main"]

#: Every command, in the order of ``emdamper --help``: the module of
#: :mod:`emdamper.cli` that builds its arguments and runs it, and its summary.
COMMANDS: dict[str, tuple[str, str]] = {
    "report": ("report", "the paper's analysis of the two prototypes: figures, tables, index.html"),
    "show": ("core", "a device's parameters with units"),
    "features": ("core", "dynamic features of one or more devices"),
    "response": ("core", "a frequency response as CSV or JSON"),
    "bode": ("core", "a Bode plot of devices and c_a values to an image file"),
    "simulate": ("simulation", "time histories of the absorber for a motion of its free end"),
    "dyno": ("simulation", "damper-dynamometer test: loops, peak force, energy per cycle"),
    "ride": ("vehicle", "stationary ride metrics on an ISO 8608 road (quarter, half or full car)"),
    "transmissibility": (
        "vehicle",
        "response per unit road displacement (quarter, half or full car)",
    ),
    "manoeuvre": (
        "manoeuvre",
        "a full car through a turn or a stop, with a road: histories, plots",
    ),
    "control": (
        "control",
        "design a controller through the absorber (LQR, LQG, H2, H-infinity), ride with it",
    ),
    "study": ("study", "a design study: a study file's designs run into a Zarr store"),
    "study-report": ("study", "a study's Pareto front, map and best designs as files"),
    "fit": ("identification", "identify the lumped parameters from measured data"),
    "fit-machine": (
        "identification",
        "the electrical constants from records with current (and voltage)",
    ),
    "synth": ("identification", "synthetic test-rig data of a device, with seeded noise"),
}


def _command(argv: Sequence[str]) -> str | None:
    # The top level has only --help and --version: the first word that is
    # not an option names the command.
    return next((a for a in argv if not a.startswith("-")), None)


def _parser(argv: Sequence[str]) -> Parser:
    """The parser, with the arguments of the command ``argv`` names only.

    Every command is listed, but only the one that runs has its arguments
    built, and only its module (with the library it fronts) is imported: the
    command line starts in the time of numpy's import and ours.
    """
    parser = Parser(prog="emdamper", description="Dynamics of electromagnetic shock absorbers.")
    parser.add_argument("--version", action="version", version=f"emdamper {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    wanted = _command(argv)
    for name, (module, summary) in COMMANDS.items():
        p = sub.add_parser(
            name,
            help=summary,
            description=summary[0].upper() + summary[1:] + ".",
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        if name == wanted:
            importlib.import_module(f"emdamper.cli.{module}").arguments(name, p)
            p.add_argument(
                "-q",
                "--quiet",
                action="store_true",
                help="no progress and no notes of what was written on stderr (errors still)",
            )
    return parser


#: The signal that asked the command to stop, once one has.
_killed: int | None = None


def _terminate(signum: int, frame: object) -> None:
    global _killed
    _killed = signum
    raise SystemExit(128 + signum)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        The exit code: 0 on success; 2 for bad input or an environment that
        refuses the work (a file system, memory), with one line on stderr;
        130 when interrupted; 3 for an internal error, a bug, which alone
        prints a traceback and asks for a report.

    """
    argv = sys.argv[1:] if argv is None else list(argv)
    if threading.current_thread() is threading.main_thread():
        # A kill (SIGTERM) unwinds like Ctrl-C, so that a half-written file or
        # directory is removed on the way out instead of left behind.
        signal.signal(signal.SIGTERM, _terminate)
    try:
        args = _parser(argv).parse_args(argv)
        args.handler(args)
        return 0
    except InputError as error:
        message = str(error).splitlines()[0] if str(error) else "invalid input"
        prefix = "" if message.startswith("emdamper") else "emdamper: "
        sys.stderr.write(f"{prefix}{message}\n")
        return 2
    except BrokenPipeError:
        return 0
    except OSError as error:
        # The environment, not emdamper: one line, as for bad input.
        where = f" ({error.filename})" if error.filename else ""
        sys.stderr.write(f"emdamper: {error.strerror or error}{where}\n")
        return 2
    except MemoryError:
        sys.stderr.write("emdamper: out of memory: ask for fewer devices, frequencies or samples\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("emdamper: interrupted\n")
        return 130
    except Exception:
        if _killed is not None:
            # The kill's exit, turned into another error by a library it
            # passed through (raised inside a C extension's callback, say).
            return 128 + _killed
        traceback.print_exc()
        sys.stderr.write(
            "emdamper: internal error: this is a bug in emdamper, not a problem with your "
            "input; please report it with the command line and the files it read\n"
        )
        return 3
