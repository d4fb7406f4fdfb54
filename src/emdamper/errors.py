"""The one exception type for a user's mistake.

Everything a user can get wrong (a parameter out of range, an unknown preset,
a malformed file, a unit that does not fit) raises :class:`InputError`. The
command line turns it into one line on stderr and exit code 2; a library user
can catch it as a ``ValueError``.
"""

from __future__ import annotations

__all__ = ["InputError"]


class InputError(ValueError):
    r"""Bad input: the message names the parameter, its value, unit and range.

    The message is always one line: a line break that comes with the user's
    own text (a quoted CSV cell, a TOML key) is written as ``\n``.

    Parameters
    ----------
    *args : object
        The message (and anything else ``ValueError`` takes).

    """

    def __init__(self, *args: object) -> None:
        if args and isinstance(args[0], str):
            one_line = args[0].replace("\r", "\\r").replace("\n", "\\n")
            args = (one_line, *args[1:])
        super().__init__(*args)
