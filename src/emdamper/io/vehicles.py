"""Vehicle TOML files: a quarter car's parameters at the top level.

::

    name = "my car"          # optional
    m_s = "400 kg"
    m_u = "40 kg"
    k_s = "20 kN/m"
    k_t = "200 kN/m"
    c_s = "1.5 kN s/m"       # optional, default 0
    c_tyre = 0               # optional, default 0

Values are SI numbers or strings with a unit, as in device files.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from emdamper.errors import InputError
from emdamper.units import Unit, to_si
from emdamper.vehicle import QUARTER_CARS, QuarterCar, quarter_car

__all__ = ["load_vehicle", "vehicle_from_toml"]

_UNITS = {
    "m_s": Unit("kg", "kg"),
    "m_u": Unit("kg", "kg"),
    "k_s": Unit("N/m", "N/m"),
    "k_t": Unit("N/m", "N/m"),
    "c_s": Unit("N s/m", "N*s/m"),
    "c_tyre": Unit("N s/m", "N*s/m"),
}


def vehicle_from_toml(text: str, default_name: str, source: str = "<string>") -> QuarterCar:
    """Parse a quarter-car file; errors name the key."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"{source}: not valid TOML: {error}") from None
    unknown = sorted(set(data) - set(_UNITS) - {"name", "description"})
    if unknown:
        raise InputError(
            f"{source}: unknown key {unknown[0]}; allowed keys are name, {', '.join(_UNITS)}"
        )
    missing = [k for k in ("m_s", "m_u", "k_s", "k_t") if k not in data]
    if missing:
        raise InputError(f"{source}: missing key {missing[0]}")
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise InputError(f"{source}: {key} = {data[key]!r} must be a string")
    try:
        values = {k: to_si(k, data[k], u) for k, u in _UNITS.items() if k in data}
        return QuarterCar(
            **values, name=data.get("name", default_name), description=data.get("description", "")
        )
    except InputError as error:
        raise InputError(f"{source}: {error}") from None


def load_vehicle(spec: str) -> QuarterCar:
    """A quarter-car preset name (any case) or the path of a vehicle TOML file."""
    if spec.lower() in QUARTER_CARS:
        return quarter_car(spec)
    path = Path(spec)
    if path.suffix.lower() != ".toml" and not path.exists():
        raise InputError(
            f"vehicle {spec!r} is neither a preset ({', '.join(QUARTER_CARS)}) nor a TOML file"
        )
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise InputError(f"cannot read vehicle file {spec!r}: {error.strerror}") from None
    return vehicle_from_toml(text, path.stem, spec)
