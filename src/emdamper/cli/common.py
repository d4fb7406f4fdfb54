"""What every subcommand shares: the parser class, argument types, output and progress."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from emdamper.errors import InputError
from emdamper.frequency import frequency_grid
from emdamper.io import files, write_text
from emdamper.network import CLOSURES
from emdamper.presets import PRESETS

__all__ = [
    "DEVICE_HELP",
    "Default",
    "Parser",
    "Progress",
    "add_device",
    "add_frequencies",
    "add_law",
    "check_format_output",
    "check_new_file",
    "emit",
    "examples",
    "frequencies",
    "note",
    "number",
    "refuse_given",
    "seed",
]

#: What a DEVICE argument may be, with every preset by name.
DEVICE_HELP = (
    f"a preset ({', '.join(name.lower() for name in PRESETS)}, any case) or a TOML device file"
)


class Default:
    """An option's default, told apart from the same value given by the user.

    :meth:`Parser.parse_args` replaces it with its value and records in
    ``args.given`` the options the user did give, so that a command can
    refuse an option that does not apply instead of ignoring it.

    Parameters
    ----------
    value : object
        The default value.

    """

    def __init__(self, value: object) -> None:
        self.value = value

    def __repr__(self) -> str:
        return repr(self.value)


class Parser(argparse.ArgumentParser):
    """An argparse parser whose usage errors are one line and exit code 2."""

    def parse_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: None = None
    ) -> argparse.Namespace:
        """Parse, then resolve :class:`Default` values.

        Parameters
        ----------
        args : sequence of str, optional
            The arguments.
        namespace : None
            Not supported (argparse's own).

        Returns
        -------
        argparse.Namespace
            The arguments, with ``given``: the set of destinations of the
            options with a :class:`Default` that the user gave.

        """
        parsed = super().parse_args(args)
        for action in _all_actions(self):
            value = getattr(parsed, action.dest, None)
            values = value if isinstance(value, list) else [value]
            if any(isinstance(v, str) and not v.strip() for v in values):
                # An empty --output would otherwise mean "standard output".
                name = action.option_strings[-1] if action.option_strings else action.metavar
                raise InputError(f"{name} is empty: give a value")
        given = set()
        for name, value in list(vars(parsed).items()):
            if isinstance(value, Default):
                setattr(parsed, name, value.value)
            elif any(isinstance(a.default, Default) and a.dest == name for a in _all_actions(self)):
                given.add(name)
        parsed.given = given
        return parsed

    def error(self, message: str) -> None:  # type: ignore[override]
        """Raise the usage error for :func:`emdamper.cli.main` to report.

        Parameters
        ----------
        message : str
            argparse's description of the mistake.

        Raises
        ------
        InputError
            Always: one line, prefixed with the command's name.

        """
        raise InputError(f"{self.prog}: {message}")


def number(text: str) -> float:
    """Parse an argument that must be a number.

    Parameters
    ----------
    text : str
        The argument.

    Returns
    -------
    float
        Its value.

    Raises
    ------
    argparse.ArgumentTypeError
        When it is not a number.

    """
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def _all_actions(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    # The parser's actions and those of its subcommands, at any depth.
    actions = list(parser._actions)
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                actions += _all_actions(sub)
    return actions


def refuse_given(args: argparse.Namespace, options: dict[str, str], reason: str) -> None:
    """Refuse options the user gave that do not apply to this call.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed by :class:`Parser` (with ``given``).
    options : dict of str to str
        Destination -> option as written (``{"c_a": "--c-a"}``).
    reason : str
        Why they do not apply, to end the message.

    Raises
    ------
    InputError
        If any of ``options`` was given.

    """
    given = [flag for dest, flag in options.items() if dest in getattr(args, "given", ())]
    if given:
        verb = "does" if len(given) == 1 else "do"
        raise InputError(f"{' and '.join(given)} {verb} not apply: {reason}")


def seed(text: str) -> int:
    """Parse a ``--seed``: an integer >= 0.

    Parameters
    ----------
    text : str
        The argument.

    Returns
    -------
    int
        The seed.

    Raises
    ------
    argparse.ArgumentTypeError
        For anything else.

    """
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer >= 0")
    return value


def examples(*lines: str) -> str:
    """The closing section of a command's help: example calls, one per line.

    Parameters
    ----------
    *lines : str
        Complete command lines, each starting with ``emdamper``.

    Returns
    -------
    str
        The text for the parser's ``epilog``.

    """
    return "examples:\n" + "".join(f"  {line}\n" for line in lines)


def add_device(parser: argparse.ArgumentParser, several: bool = False) -> None:
    """Add the DEVICE positional argument (one, or ``several``) to a command.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    several : bool
        Take one or more devices.

    """
    if several:
        parser.add_argument("devices", nargs="+", metavar="DEVICE", help=f"{DEVICE_HELP}; several")
    else:
        parser.add_argument("device", metavar="DEVICE", help=DEVICE_HELP)


def add_law(parser: argparse.ArgumentParser) -> None:
    """Add ``--c-a`` and ``--closure`` to a command.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.

    """
    parser.add_argument(
        "--c-a",
        type=number,
        default=Default(0.0),
        metavar="X",
        help="damping-law gain c_a [N s/m] (default 0)",
    )
    parser.add_argument(
        "--closure",
        choices=CLOSURES,
        default=Default("free-end"),
        help="speed the damping law feeds back (default free-end)",
    )


def add_frequencies(parser: argparse.ArgumentParser) -> None:
    """Add ``--f-min --f-max --points`` or ``--frequencies`` to a command.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.

    """
    parser.add_argument(
        "--f-min",
        type=number,
        default=Default(0.1),
        metavar="F",
        help="lowest frequency [Hz] (default 0.1)",
    )
    parser.add_argument(
        "--f-max",
        type=number,
        default=Default(1000.0),
        metavar="F",
        help="highest frequency [Hz] (default 1000)",
    )
    parser.add_argument(
        "--points",
        type=int,
        default=Default(500),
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
    """The frequencies the arguments ask for.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed :func:`add_frequencies` arguments.

    Returns
    -------
    numpy.ndarray
        ``--frequencies`` as given, else the log grid ``--f-min`` to
        ``--f-max`` [Hz].

    """
    if args.frequencies is not None:
        refuse_given(
            args,
            {"f_min": "--f-min", "f_max": "--f-max", "points": "--points"},
            "--frequencies gives the frequencies themselves",
        )
        return np.asarray(args.frequencies, dtype=float)
    return frequency_grid(args.f_min, args.f_max, args.points)


def check_format_output(args: argparse.Namespace) -> None:
    """Refuse, before the work, an ``--output`` whose suffix is not ``--format``'s.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments (``output``, ``format`` and ``force``).

    Raises
    ------
    InputError
        For ``out.png`` with CSV, say, or an existing file without ``--force``.

    """
    if getattr(args, "output", None):
        check_new_file(args.output, args.force, (f".{args.format}",))


def emit(text: str, args: argparse.Namespace, what: str) -> None:
    """Write ``text`` to ``--output`` (atomically, ``--force`` to replace) or stdout.

    Parameters
    ----------
    text : str
        The command's output.
    args : argparse.Namespace
        The parsed arguments (``output`` and ``force``, when the command has them).
    what : str
        What ``text`` is, for the note of a written file.

    """
    if getattr(args, "output", None):
        write_text(args.output, text, args.force)
        note(args, f"{what} written to {args.output}")
    else:
        sys.stdout.write(text)


def check_new_file(
    path: str, force: bool, suffixes: tuple[str, ...], option: str = "--output"
) -> Path:
    """Refuse an output file of the wrong kind, or one that exists without ``--force``.

    Parameters
    ----------
    path : str
        The file asked for.
    force : bool
        Whether an existing file may be replaced.
    suffixes : tuple of str
        The suffixes allowed (``(".png", ".svg", ".pdf")``).
    option : str
        The option that named the file, for messages.

    Returns
    -------
    pathlib.Path
        The path.

    Raises
    ------
    InputError
        For another suffix, an existing file without ``force``, a directory,
        or a directory that does not exist (checked before any work).

    """
    output = Path(path)
    if output.suffix.lower() not in suffixes:
        raise InputError(f"{option} {path!r}: the file must end in {', '.join(suffixes)}")
    return files.check_new_file(output, force)


def note(args: argparse.Namespace, text: str) -> None:
    """Tell the user, on stderr, what a command wrote and where (not with ``--quiet``).

    Standard output stays the command's data (a table, JSON, CSV), so that
    it can be piped.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments (``quiet``).
    text : str
        One line, without the newline.

    """
    if not getattr(args, "quiet", False):
        sys.stderr.write(f"emdamper {args.command}: {text}\n")


class Progress:
    """Progress of a long command on stderr.

    In a terminal, one status line rewritten in place (with a bar for a
    fraction); otherwise (piped, in CI) a line per stage and per quarter of
    the work, so that a log shows the command is alive. Nothing with
    ``quiet``.

    Parameters
    ----------
    label : str
        The command's name, shown before each line.
    quiet : bool
        Show nothing.

    """

    def __init__(self, label: str, quiet: bool = False) -> None:
        self.label = label
        self.quiet = quiet
        self.terminal = sys.stderr.isatty()
        self._quarter = -1

    def message(self, text: str) -> None:
        """Show a stage.

        Parameters
        ----------
        text : str
            What is being done.

        """
        if self.quiet:
            return
        if self.terminal:
            sys.stderr.write(f"\r\033[K{self.label}: {text}")
        else:
            sys.stderr.write(f"{self.label}: {text}\n")
        sys.stderr.flush()

    def fraction(self, done: float) -> None:
        """Show the completed fraction of the work.

        Parameters
        ----------
        done : float
            The fraction of the work done [-], 0 to 1.

        """
        if self.quiet:
            return
        done = min(1.0, max(0.0, done))
        if self.terminal:
            width = 30
            filled = round(width * done)
            sys.stderr.write(
                f"\r\033[K{self.label}: [{'#' * filled}{'.' * (width - filled)}] {100 * done:3.0f}%"
            )
        elif int(4 * done) > self._quarter:
            self._quarter = int(4 * done)
            sys.stderr.write(f"{self.label}: {25 * self._quarter} %\n")
        sys.stderr.flush()

    def close(self) -> None:
        """End the status line of a terminal."""
        if self.terminal and not self.quiet:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


def numbers(count: int, names: str) -> Callable[[str], tuple[float, ...]]:
    """An argument of ``count`` comma-separated numbers (``names`` for the message)."""

    def parse(text: str) -> tuple[float, ...]:
        parts = text.split(",")
        try:
            values = tuple(float(p) for p in parts)
        except ValueError:
            values = ()
        if len(values) != count:
            raise argparse.ArgumentTypeError(f"{text!r} must be {count} numbers: {names}")
        return values

    return parse
