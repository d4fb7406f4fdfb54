"""Device TOML files.

Two layouts, both with an optional top-level ``name`` and ``description``.
Values are numbers in SI units or strings with a unit (:mod:`emdamper.io.units`);
``c_1 = inf`` is valid TOML for a leak-free transmission.

Lumped::

    name = "ROT"
    [parameters]
    m_eq = "5.6 kg"
    c_eq = "250 N s/m"
    c_1 = inf
    c_m = 50.0
    k_m = "200 kN/m"

Rotary (:class:`~emdamper.transmission.RotaryDesign`): ``J_out``
[kg m^2], ``Gamma_out`` [N m s/rad, default 0], optional ``m_linear`` [kg] and
``c_linear`` [N s/m], ``c_1``, ``c_m``, ``k_m``, and the transmission as
exactly one of ``tau`` [m/rad], ``lead`` [m/rev] (a ball screw),
``displacement`` [m^3/rev] with ``piston_area`` [m^2] (a pump and cylinder), or
``lever_arm`` [m]::

    [rotary]
    J_out = "2e-3 kg m^2"
    lead = "20 mm"
    c_1 = inf
    c_m = 50
    k_m = "200 kN/m"

Writing a device produces a file that reads back to an identical device: the
lumped layout for a lumped device; for a rotary one, the rotary layout with
the resolved ``tau``. Floats are written with ``repr``, which round-trips.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import tomli_w

from emdamper.device import Device
from emdamper.errors import InputError
from emdamper.io.files import parse_toml, read_text
from emdamper.io.units import Unit, to_si
from emdamper.parameters import FIELDS, Parameters
from emdamper.presets import PRESETS, preset
from emdamper.transmission import (
    RotaryDesign,
    tau_from_ball_screw,
    tau_from_lever,
    tau_from_pump,
)

__all__ = ["device_from_toml", "device_to_toml", "load_device", "read_device"]

_LUMPED_UNITS = {name: Unit(unit, unit.replace(" ", "*")) for name, (unit, *_) in FIELDS.items()}

_ROTARY_UNITS: dict[str, Unit] = {
    "J_out": Unit("kg m^2", "kg*m**2"),
    "Gamma_out": Unit("N m s/rad", "N*m*s/rad"),
    "m_linear": Unit("kg", "kg"),
    "c_linear": Unit("N s/m", "N*s/m"),
    "tau": Unit("m/rad", "m/rad"),
    "lead": Unit("m/rev", "m", per_revolution=True),
    "displacement": Unit("m^3/rev", "m**3", per_revolution=True),
    "piston_area": Unit("m^2", "m**2"),
    "lever_arm": Unit("m", "m"),
    **{k: _LUMPED_UNITS[k] for k in ("c_1", "c_m", "k_m")},
}

#: The ways of giving the transmission, each a set of keys.
_TRANSMISSIONS: dict[tuple[str, ...], Any] = {
    ("tau",): lambda v: v["tau"],
    ("lead",): lambda v: tau_from_ball_screw(v["lead"]),
    ("displacement", "piston_area"): lambda v: tau_from_pump(v["displacement"], v["piston_area"]),
    ("lever_arm",): lambda v: tau_from_lever(v["lever_arm"]),
}


def _convert(
    table: Mapping[str, Any], units: Mapping[str, Unit], section: str, source: str
) -> dict[str, float]:
    unknown = sorted(set(table) - set(units))
    if unknown:
        raise InputError(
            f"{source}: unknown key {section}.{unknown[0]}; allowed keys are {', '.join(units)}"
        )
    converted = {}
    for key, value in table.items():
        try:
            converted[key] = to_si(f"{section}.{key}", value, units[key])
        except InputError as error:
            raise InputError(f"{source}: {error}") from None
    return converted


def _require(values: Mapping[str, float], keys: tuple[str, ...], section: str, source: str) -> None:
    missing = [k for k in keys if k not in values]
    if missing:
        raise InputError(f"{source}: missing key {section}.{missing[0]}")


def _checked(build: Any, section: str, source: str) -> Any:
    try:
        return build()
    except InputError as error:
        raise InputError(f"{source}: {section}.{error}") from None


def _rotary(table: Mapping[str, Any], source: str) -> RotaryDesign:
    values = _convert(table, _ROTARY_UNITS, "rotary", source)
    _require(values, ("J_out", "c_1", "c_m", "k_m"), "rotary", source)
    given = [keys for keys in _TRANSMISSIONS if any(k in values for k in keys)]
    if len(given) != 1:
        choices = " | ".join("+".join(keys) for keys in _TRANSMISSIONS)
        found = ", ".join("+".join(keys) for keys in given) or "none"
        raise InputError(
            f"{source}: the [rotary] transmission must be given by exactly one of "
            f"{choices} (found: {found})"
        )
    _require(values, given[0], "rotary", source)
    tau = _checked(lambda: _TRANSMISSIONS[given[0]](values), "rotary", source)
    rotary: RotaryDesign = _checked(
        lambda: RotaryDesign(
            J_out=values["J_out"],
            Gamma_out=values.get("Gamma_out", 0.0),
            tau=tau,
            c_1=values["c_1"],
            c_m=values["c_m"],
            k_m=values["k_m"],
            m_linear=values.get("m_linear", 0.0),
            c_linear=values.get("c_linear", 0.0),
        ),
        "rotary",
        source,
    )
    return rotary


def device_from_toml(text: str, default_name: str, source: str = "<string>") -> Device:
    """Parse a device file's text.

    Parameters
    ----------
    text : str
        TOML text in one of the two layouts (module docstring).
    default_name : str
        Name used when the file has no ``name`` (the file's stem).
    source : str
        Where the text came from, prefixed to error messages.

    Returns
    -------
    Device
        The device; a rotary file keeps its rotary data.

    Raises
    ------
    InputError
        For invalid TOML, unknown or missing keys, wrong units and bad values;
        the message names the key.

    """
    data = parse_toml(text, source)
    allowed = {"name", "description", "parameters", "rotary"}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise InputError(
            f"{source}: unknown key {unknown[0]}; allowed keys are {', '.join(sorted(allowed))}"
        )
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise InputError(f"{source}: {key} = {data[key]!r} must be a string")
    name = data.get("name", default_name)
    description = data.get("description", "")
    layouts = [k for k in ("parameters", "rotary") if k in data]
    if len(layouts) != 1:
        raise InputError(
            f"{source}: a device file needs exactly one of the tables [parameters] or [rotary]"
        )
    table = data[layouts[0]]
    if not isinstance(table, dict):
        raise InputError(f"{source}: {layouts[0]} must be a table")
    if layouts[0] == "rotary":
        rotary = _rotary(table, source)
        return _named(lambda: Device.from_rotary(name, rotary, description), source)
    values = _convert(table, _LUMPED_UNITS, "parameters", source)
    _require(values, tuple(FIELDS), "parameters", source)
    parameters = _checked(lambda: Parameters(**values), "parameters", source)
    return _named(lambda: Device(name=name, parameters=parameters, description=description), source)


def _named(build: Callable[[], Device], source: str) -> Device:
    # The device's own checks (its name), with the file's name in front.
    try:
        return build()
    except InputError as error:
        raise InputError(f"{source}: {error}") from None


def device_to_toml(device: Device) -> str:
    """TOML text that :func:`device_from_toml` reads back to ``device``.

    Parameters
    ----------
    device : Device
        One device.

    Returns
    -------
    str
        The lumped layout, or the rotary layout with the resolved ``tau``;
        SI numbers written with ``repr``.

    """
    data: dict[str, Any] = {"name": device.name}
    if device.description:
        data["description"] = device.description
    if device.rotary is not None:
        r = device.rotary
        data["rotary"] = {
            "J_out": r.J_out,
            "Gamma_out": r.Gamma_out,
            "tau": r.tau,
            "m_linear": r.m_linear,
            "c_linear": r.c_linear,
            "c_1": r.c_1,
            "c_m": r.c_m,
            "k_m": r.k_m,
        }
    else:
        data["parameters"] = {k: float(v) for k, v in device.parameters.as_dict().items()}
    return tomli_w.dumps(data)


def read_device(path: str | os.PathLike[str]) -> Device:
    """Read a device file.

    Parameters
    ----------
    path : str or path
        A TOML device file.

    Returns
    -------
    Device
        The device; its name defaults to the file's stem.

    Raises
    ------
    InputError
        For an unreadable file (:func:`emdamper.io.files.read_text`) or invalid
        content (the message names the key).

    """
    path = Path(path)
    return device_from_toml(read_text(path, "device"), default_name=path.stem, source=str(path))


def load_device(spec: str | os.PathLike[str]) -> Device:
    """A preset or a device file.

    Parameters
    ----------
    spec : str or path
        A preset name (any case: ``eha``, ``rot``) or the path of a TOML
        device file.

    Returns
    -------
    Device
        The device; a file's name defaults to its stem.

    Raises
    ------
    InputError
        If ``spec`` is neither (the message lists the presets), or the file
        is unreadable or invalid (the message names the key).

    """
    spec = os.fspath(spec)
    if spec.upper() in PRESETS:
        return preset(spec)
    path = Path(spec)
    if path.suffix.lower() == ".toml" or path.exists():
        return read_device(path)
    raise InputError(
        f"device {spec!r} is neither a preset ({', '.join(PRESETS)}) nor an existing TOML file"
    )
