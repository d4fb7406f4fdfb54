"""The one exception type for a user's mistake.

Everything a user can get wrong (a parameter out of range, an unknown preset,
a malformed file, a unit that does not fit) raises :class:`InputError`. The
command line turns it into one line on stderr and exit code 2; a library user
can catch it as a ``ValueError``.
"""

from __future__ import annotations

__all__ = ["InputError"]


class InputError(ValueError):
    """Bad input: the message names the parameter, its value, unit and range."""
