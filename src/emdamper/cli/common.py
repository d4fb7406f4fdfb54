"""What every subcommand shares: the parser class, argument types, output and progress."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from emdamper.errors import InputError
from emdamper.frequency import frequency_grid
from emdamper.io import write_text
from emdamper.network import CLOSURES

__all__ = [
    "Parser",
    "Progress",
    "add_frequencies",
    "add_law",
    "check_new_file",
    "emit",
    "frequencies",
    "number",
]


class Parser(argparse.ArgumentParser):
    """An argparse parser whose usage errors are one line and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        """Raise the usage error for :func:`emdamper.cli.main` to report."""
        raise InputError(f"{self.prog}: {message}")


def number(text: str) -> float:
    """An argument that must be a number."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def add_law(parser: argparse.ArgumentParser) -> None:
    """``--c-a`` and ``--closure``."""
    parser.add_argument(
        "--c-a",
        type=number,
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


def add_frequencies(parser: argparse.ArgumentParser) -> None:
    """``--f-min --f-max --points`` or ``--frequencies``."""
    parser.add_argument(
        "--f-min", type=number, default=0.1, metavar="F", help="lowest frequency [Hz] (default 0.1)"
    )
    parser.add_argument(
        "--f-max",
        type=number,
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
        type=number,
        nargs="+",
        metavar="F",
        help="explicit frequencies [Hz] instead of a range",
    )


def frequencies(args: argparse.Namespace) -> np.ndarray:
    """The frequencies [Hz] the arguments ask for."""
    if args.frequencies is not None:
        return np.asarray(args.frequencies, dtype=float)
    return frequency_grid(args.f_min, args.f_max, args.points)


def emit(text: str, args: argparse.Namespace) -> None:
    """Write ``text`` to ``--output`` (atomically, ``--force`` to replace) or stdout."""
    if getattr(args, "output", None):
        write_text(args.output, text, args.force)
    else:
        sys.stdout.write(text)


def check_new_file(
    path: str, force: bool, suffixes: tuple[str, ...], option: str = "--output"
) -> Path:
    """Refuse an output file of the wrong kind, or one that exists without ``--force``."""
    output = Path(path)
    if output.suffix.lower() not in suffixes:
        raise InputError(f"{option} {path!r}: the file must end in {', '.join(suffixes)}")
    if output.exists() and not force:
        raise InputError(f"{path!r} exists; use --force to overwrite it")
    return output


class Progress:
    """A progress bar on stderr when it is a terminal; silent otherwise."""

    def __init__(self, label: str) -> None:
        self.label = label
        self.enabled = sys.stderr.isatty()

    def message(self, text: str) -> None:
        """Show a status line."""
        if self.enabled:
            sys.stderr.write(f"\r\033[K{self.label}: {text}")
            sys.stderr.flush()

    def fraction(self, done: float) -> None:
        """Show a bar for the completed fraction (0 to 1)."""
        if self.enabled:
            width = 30
            filled = round(width * min(1.0, max(0.0, done)))
            sys.stderr.write(
                f"\r\033[K{self.label}: [{'#' * filled}{'.' * (width - filled)}] {100 * done:3.0f}%"
            )
            sys.stderr.flush()

    def close(self) -> None:
        """Clear the line."""
        if self.enabled:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()
