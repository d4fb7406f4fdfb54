"""Physical values given as numbers in SI units or as strings with a unit.

Device files may say ``k_m = "200 kN/m"`` or ``lead = "20 mm"``; this module
turns such strings into SI numbers with the units library pint, and refuses a
unit of the wrong dimension (a mass given in N/m) with a message naming the
key. pint is imported only when a string actually has to be parsed.

Angles: pint treats the radian as dimensionless, which is right for ``tau``
[m/rad] (``"3 mm/rad"`` and ``"3 mm"`` mean the same) but would make
``"20 mm/rev"`` a length of ``20 mm / 2 pi``. Quantities defined *per
revolution* (a lead, a pump displacement) are therefore converted to their
unit per revolution when the string names an angle, and read as already per
revolution when it does not (``"20 mm"`` is 20 mm per revolution).
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass
from typing import Any

from emdamper.errors import InputError
from emdamper.io.files import parse_float

__all__ = ["Unit", "to_si"]

_ANGLE_UNITS = frozenset({"rev", "revolution", "turn", "radian", "degree", "cycle", "arcminute"})

# A value string is one number and a unit, nothing else: pint alone would
# evaluate arithmetic ("5,6 kg" as 56 kg, "2**10 kg", towers of powers that
# never finish). The unit is names, products, quotients, parentheses and
# small integer powers.
_VALUE = re.compile(
    r"\s*+(?P<number>[+-]?(?:(?:\d++\.?\d*+|\.\d++)(?:[eE][+-]?\d++)?|inf(?:inity)?))"
    # Possessive: each token is taken whole, never split again on a failed
    # match (nested repeats would otherwise backtrack exponentially).
    r"(?P<unit>(?:\s*+(?:[A-Za-z_\u00b5\u03bc\u03a9\u00b0][A-Za-z_0-9\u00b5\u03bc\u03a9\u00b0]*+"
    r"|[*/()]|(?:\^|\*\*)-?\d{1,2}+))*+)\s*+",
    re.IGNORECASE,
)
_POWER_OF_POWER = re.compile(r"(?:\^|\*\*)-?\d++\s*+(?:\^|\*\*)")


@dataclass(frozen=True)
class Unit:
    """The SI unit a value is expected in.

    Attributes
    ----------
    text : str
        Human form, for messages (``"N s/m"``).
    pint : str
        The same in pint's syntax (``"N*s/m"``).
    per_revolution : bool
        Whether the quantity is defined per revolution (see module docstring).

    """

    text: str
    pint: str
    per_revolution: bool = False


@functools.cache
def _registry() -> Any:
    import pint

    registry: Any = pint.UnitRegistry()
    registry.define("rev = revolution")
    return registry


def to_si(key: str, value: Any, unit: Unit) -> float:
    """Convert a number (already SI) or a unit string to a float in ``unit``.

    Parameters
    ----------
    key : str
        The key the value belongs to, for messages.
    value : int, float or str
        A number in SI units, or a string such as ``"200 kN/m"``.
    unit : Unit
        The expected unit.

    Returns
    -------
    float
        The value in ``unit`` (range checks are the caller's).

    Raises
    ------
    InputError
        For a string that is not a quantity, a unit of the wrong dimension,
        or a value that is neither a number nor a string.

    Examples
    --------
    >>> to_si("k_m", "200 kN/m", Unit("N/m", "N/m"))
    200000.0
    >>> to_si("lead", "20 mm/rev", Unit("m/rev", "m", per_revolution=True))
    0.02

    """
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise InputError(
            f"{key} = {value!r} is not allowed: {key} must be a number in {unit.text} "
            f'or a string with a unit, such as "1 {unit.text}"'
        )
    if not isinstance(value, str):
        try:
            return float(value)
        except OverflowError:
            raise InputError(
                f"{key} = {value!r} is not allowed: it is too large for a float (at most 1.8e308)"
            ) from None
    match = _VALUE.fullmatch(value)
    unit_text = "" if match is None else match["unit"].strip()
    # A unit neither starts with an operator nor raises a power to a power
    # ("kg^9^9" would make pint compute 9^9 first).
    if match is None or unit_text.startswith(("*", "/", "^")) or _POWER_OF_POWER.search(unit_text):
        raise InputError(
            f"{key} = {value!r} is not one number and a unit: write it as "
            f'"1.5 {unit.text}" (a decimal point, no arithmetic)'
        )
    try:
        number = parse_float(match["number"])
    except InputError as error:
        raise InputError(f"{key} = {value!r} is not allowed: {error}") from None
    import pint

    registry = _registry()
    try:
        quantity = registry.Quantity(number, registry.parse_units(match["unit"].strip() or ""))
    except Exception as error:  # pint raises many types for unparsable text
        detail = f" ({error})" if str(error) else ""
        raise InputError(
            f"{key} = {value!r} is not a quantity pint can read{detail}; "
            f'write a number and a unit, such as "1 {unit.text}"'
        ) from None
    target = unit.pint
    if unit.per_revolution and any(n in _ANGLE_UNITS for n, _ in quantity.unit_items()):
        target = f"({target})/revolution"
    try:
        magnitude = float(quantity.to(target).magnitude)
    except pint.errors.DimensionalityError:
        raise InputError(f"{key} = {value!r} has the wrong unit: {key} is in {unit.text}") from None
    except Exception as error:  # pint fails in other ways on odd units (found by fuzzing)
        detail = f" ({type(error).__name__}: {error})" if str(error) else ""
        raise InputError(
            f"{key} = {value!r} cannot be converted to {unit.text}{detail}; "
            f'write a number and a unit, such as "1 {unit.text}"'
        ) from None
    if math.isnan(magnitude):
        raise InputError(f"{key} = {value!r} is not allowed: {key} must not be NaN")
    return magnitude
