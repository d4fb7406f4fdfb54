"""Machine TOML files: a ``[machine]`` table of :class:`~emdamper.machine.Machine`.

::

    name = "PMSM 48 V"          # optional
    [machine]
    k_t = "0.5 N m/A"
    k_e = "0.5 V s/rad"
    R = "0.2 ohm"
    L = "0.5 mH"
    tau_m = "8.3 mm/rad"        # equivalent-mass speed per machine angular speed
    current_limit = "50 A"      # optional, default none
    bandwidth_hz = 1000         # optional, current loop [Hz]

Values are SI numbers or strings with a unit, as in device files.
"""

from __future__ import annotations

import os

import tomli_w

from emdamper.errors import InputError
from emdamper.io.files import parse_toml, read_text
from emdamper.io.units import Unit, to_si
from emdamper.machine import Machine

__all__ = ["machine_from_toml", "machine_to_toml", "read_machine"]

_UNITS: dict[str, Unit] = {
    "k_t": Unit("N m/A", "N*m/A"),
    "k_e": Unit("V s/rad", "V*s/rad"),
    "R": Unit("ohm", "ohm"),
    "L": Unit("H", "H"),
    "tau_m": Unit("m/rad", "m/rad"),
    "current_limit": Unit("A", "A"),
    "bandwidth_hz": Unit("Hz", "Hz"),
}
_REQUIRED = ("k_t", "k_e", "R", "L", "tau_m")


def machine_from_toml(text: str, source: str = "<string>") -> Machine:
    """Parse a machine file's text.

    Parameters
    ----------
    text : str
        TOML text with a ``[machine]`` table (module docstring).
    source : str
        Where the text came from, prefixed to error messages.

    Returns
    -------
    Machine
        The machine.

    Raises
    ------
    InputError
        For invalid TOML, unknown or missing keys, wrong units and bad values;
        the message names the key.

    """
    data = parse_toml(text, source)
    unknown = sorted(set(data) - {"name", "description", "machine"})
    if unknown:
        raise InputError(f"{source}: unknown key {unknown[0]}; a machine file has [machine]")
    table = data.get("machine")
    if not isinstance(table, dict):
        raise InputError(f"{source}: a machine file needs a [machine] table")
    extra = sorted(set(table) - set(_UNITS))
    if extra:
        raise InputError(
            f"{source}: unknown key machine.{extra[0]}; allowed keys are {', '.join(_UNITS)}"
        )
    missing = [k for k in _REQUIRED if k not in table]
    if missing:
        raise InputError(f"{source}: missing key machine.{missing[0]}")
    try:
        values = {k: to_si(f"machine.{k}", v, _UNITS[k]) for k, v in table.items()}
        return Machine(**values)
    except InputError as error:
        raise InputError(f"{source}: {error}") from None


def machine_to_toml(machine: Machine) -> str:
    """TOML text that :func:`machine_from_toml` reads back to ``machine``.

    Parameters
    ----------
    machine : Machine
        The machine.

    Returns
    -------
    str
        A ``[machine]`` table in SI numbers.

    """
    return tomli_w.dumps({"machine": {k: getattr(machine, k) for k in _UNITS}})


def read_machine(path: str | os.PathLike[str]) -> Machine:
    """Read a machine file.

    Parameters
    ----------
    path : str or path
        A TOML machine file.

    Returns
    -------
    Machine
        The machine.

    Raises
    ------
    InputError
        For an unreadable file or invalid content (the key named).

    """
    return machine_from_toml(read_text(path, "machine"), str(path))
