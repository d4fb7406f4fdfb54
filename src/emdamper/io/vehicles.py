"""Vehicle TOML files: a quarter car's parameters at the top level.

::

    name = "my car"          # optional
    m_s = "400 kg"
    m_u = "40 kg"
    k_s = "20 kN/m"
    k_t = "200 kN/m"
    c_s = "1.5 kN s/m"       # optional, default 0
    c_tyre = 0               # optional, default 0

A half car (:class:`~emdamper.vehicle.half_car.HalfCar`) has ``m_s``, ``I_y``
[kg m^2], ``a``, ``b`` [m] and per axle ``m_uf``/``m_ur``,
``k_sf``/``k_sr``, ``k_tf``/``k_tr``, optionally ``c_sf``/``c_sr`` and
``c_tf``/``c_tr``; a file with ``I_y`` is read as a half car.

A full car (:class:`~emdamper.vehicle.full_car.FullCar`) adds ``I_x``
[kg m^2], ``track_f``/``track_r`` [m], optionally ``k_arb_f``/``k_arb_r``
[N m/rad], ``h_cg``, ``h_rf``/``h_rr`` (roll centres) and ``h_pc`` (pitch
centre) [m]; the per-axle values are one corner's, the same left and right,
and a table per corner overrides them where the car is not symmetric::

    [corners.rear_right]
    k_s = "20 kN/m"          # m_u, k_s, k_t, c_s, c_t

A file with ``I_x`` is read as a full car.

Values are SI numbers or strings with a unit, as in device files.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from emdamper.errors import InputError
from emdamper.io.files import parse_toml, read_text
from emdamper.io.units import Unit, to_si
from emdamper.vehicle.full_car import (
    CORNER_KEYS,
    CORNERS,
    FULL_CARS,
    OPTIONAL,
    UNITS,
    FullCar,
    full_car,
)
from emdamper.vehicle.half_car import HALF_CARS, HalfCar, half_car
from emdamper.vehicle.quarter_car import QUARTER_CARS, QuarterCar, quarter_car

__all__ = ["load_vehicle", "vehicle_from_toml"]

_UNITS = {
    "m_s": Unit("kg", "kg"),
    "m_u": Unit("kg", "kg"),
    "k_s": Unit("N/m", "N/m"),
    "k_t": Unit("N/m", "N/m"),
    "c_s": Unit("N s/m", "N*s/m"),
    "c_tyre": Unit("N s/m", "N*s/m"),
}


_HALF_UNITS = {
    "m_s": Unit("kg", "kg"),
    "I_y": Unit("kg m^2", "kg*m**2"),
    "a": Unit("m", "m"),
    "b": Unit("m", "m"),
    **{f"m_u{x}": Unit("kg", "kg") for x in "fr"},
    **{f"k_s{x}": Unit("N/m", "N/m") for x in "fr"},
    **{f"k_t{x}": Unit("N/m", "N/m") for x in "fr"},
    **{f"c_s{x}": Unit("N s/m", "N*s/m") for x in "fr"},
    **{f"c_t{x}": Unit("N s/m", "N*s/m") for x in "fr"},
}


def _pint(text: str) -> Unit:
    # "N m/rad" -> "N*m/rad", "kg m^2" -> "kg*m**2"
    return Unit(text, text.replace(" ", "*").replace("^", "**"))


_FULL_UNITS = {key: _pint(unit) for key, unit in UNITS.items()}
_CORNER_UNITS = {key: _pint(unit) for key, unit in CORNER_KEYS.items()}


def vehicle_from_toml(
    text: str, default_name: str, source: str = "<string>"
) -> QuarterCar | HalfCar | FullCar:
    """Parse a vehicle file (a full car when it has ``I_x``, a half car when it has ``I_y``).

    Parameters
    ----------
    text : str
        The file's text (module docstring for the keys).
    default_name : str
        Name used when the file has no ``name`` (the file's stem).
    source : str
        Where the text came from, prefixed to error messages.

    Returns
    -------
    QuarterCar, HalfCar or FullCar
        The vehicle.

    Raises
    ------
    InputError
        For invalid TOML, unknown or missing keys, wrong units and bad values;
        the message names the key.

    """
    data = parse_toml(text, source)
    if "I_x" in data:
        return _full_car(data, default_name, source)
    half = "I_y" in data
    units = _HALF_UNITS if half else _UNITS
    unknown = sorted(set(data) - set(units) - {"name", "description"})
    if unknown:
        allowed = ", ".join(units)
        raise InputError(f"{source}: unknown key {unknown[0]}; allowed keys are name, {allowed}")
    missing = [k for k in units if not k.startswith("c_") and k not in data]
    if missing:
        raise InputError(f"{source}: missing key {missing[0]}")
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise InputError(f"{source}: {key} = {data[key]!r} must be a string")
    try:
        values = {k: to_si(k, data[k], u) for k, u in units.items() if k in data}
        name, description = data.get("name", default_name), data.get("description", "")
        if half:
            return HalfCar(**values, name=name, description=description)
        return QuarterCar(**values, name=name, description=description)
    except InputError as error:
        raise InputError(f"{source}: {error}") from None


def _full_car(data: dict[str, Any], default_name: str, source: str) -> FullCar:
    """A full car from a parsed file (:func:`vehicle_from_toml`)."""
    unknown = sorted(set(data) - set(_FULL_UNITS) - {"name", "description", "corners"})
    if unknown:
        allowed = ", ".join(_FULL_UNITS)
        raise InputError(
            f"{source}: unknown key {unknown[0]}; a full car's keys are name, description, "
            f"{allowed} and [corners.NAME] tables"
        )
    missing = [k for k in _FULL_UNITS if k not in OPTIONAL and k not in data]
    if missing:
        raise InputError(f"{source}: missing key {missing[0]} (a file with I_x is a full car)")
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise InputError(f"{source}: {key} = {data[key]!r} must be a string")
    corners = data.get("corners", {})
    if not isinstance(corners, dict) or any(not isinstance(v, dict) for v in corners.values()):
        raise InputError(
            f"{source}: corners must be tables [corners.NAME], NAME one of {', '.join(CORNERS)}"
        )
    try:
        values = {k: to_si(k, data[k], u) for k, u in _FULL_UNITS.items() if k in data}
        overrides = {}
        for corner, table in corners.items():
            if corner not in CORNERS:
                raise InputError(
                    f"unknown corner {corner!r} in [corners]; the corners are {', '.join(CORNERS)}"
                )
            for key in table:
                if key not in _CORNER_UNITS:
                    raise InputError(
                        f"corners.{corner}: unknown key {key}; a corner may set "
                        f"{', '.join(_CORNER_UNITS)}"
                    )
            overrides[corner] = {
                k: to_si(f"corners.{corner}.{k}", v, _CORNER_UNITS[k]) for k, v in table.items()
            }
        name, description = data.get("name", default_name), data.get("description", "")
        return FullCar(**values, overrides=overrides, name=name, description=description)
    except InputError as error:
        raise InputError(f"{source}: {error}") from None


def load_vehicle(spec: str | os.PathLike[str]) -> QuarterCar | HalfCar | FullCar:
    """A vehicle preset or a vehicle file.

    Parameters
    ----------
    spec : str or path
        A preset name (any case: ``matlab``, ``passenger``,
        ``passenger-half``, ``passenger-full``) or the path of a vehicle
        TOML file.

    Returns
    -------
    QuarterCar, HalfCar or FullCar
        The vehicle; a file with ``I_x`` is a full car, one with ``I_y``
        only a half car.

    Raises
    ------
    InputError
        If ``spec`` is neither (the message lists the presets), or the file
        is unreadable or invalid (the message names the key).

    """
    spec = os.fspath(spec)
    if spec.lower() in QUARTER_CARS:
        return quarter_car(spec)
    if spec.lower() in HALF_CARS:
        return half_car(spec)
    if spec.lower() in FULL_CARS:
        return full_car(spec)
    path = Path(spec)
    if path.suffix.lower() != ".toml" and not path.exists():
        presets = ", ".join([*QUARTER_CARS, *HALF_CARS, *FULL_CARS])
        raise InputError(f"vehicle {spec!r} is neither a preset ({presets}) nor a TOML file")
    return vehicle_from_toml(read_text(path, "vehicle"), path.stem, str(path))
