"""The study file: what is studied, over which variables, kept, constrained and sought.

::

    device = "rot"                          # a preset or a device file
    vehicle = "matlab"                      # a quarter-car preset or file
    law = { name = "viscous", c_a = 1000.0 }
    road = { class = "C", speed = 20.0 }
    metrics = ["weighted_body_acceleration_rms", "suspension_deflection_rms"]
    [variables]                             # named by their place
    "vehicle.c_s" = { linspace = [0.0, 3000.0, 31] }
    "law.c_a" = { logspace = [2.0, 4.0, 21] }   # 1e2 .. 1e4 N s/m
    [constraints]
    suspension_deflection_rms = { max = "20 mm" }
    stable = true
    [objectives]
    minimize = ["weighted_body_acceleration_rms", "dynamic_tyre_load_rms"]

``metrics`` (every metric of ``emdamper.vehicle.metrics.METRIC_UNITS``
by default, and ``stable``) are the results kept; a constraint bounds a
metric (``max``, ``min``, a number in SI or a quantity), or asks
``stable = true``; the objectives are minimised or maximised. Variables and
``[sample]``: :mod:`emdamper.study.space`. The engine takes a quarter car
(its compiled batch route); the other cars are to come.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from emdamper.device import Device
from emdamper.errors import InputError
from emdamper.io import load_device
from emdamper.io.files import parse_toml, read_text
from emdamper.io.units import Unit, to_si
from emdamper.io.vehicles import load_vehicle
from emdamper.study.space import DesignSpace, design_space
from emdamper.vehicle.loop import LAWS, Law
from emdamper.vehicle.metrics import METRIC_UNITS
from emdamper.vehicle.quarter_car import QuarterCar
from emdamper.vehicle.road import CLASSES

__all__ = ["KEYS", "Study", "read_study", "study_from_toml"]

#: The study file's top-level keys.
KEYS = (
    "name",
    "device",
    "vehicle",
    "law",
    "road",
    "metrics",
    "variables",
    "sample",
    "constraints",
    "objectives",
)
_METRICS = (*METRIC_UNITS, "stable")


@dataclass(frozen=True)
class Study:
    """A parsed study.

    Attributes
    ----------
    name : str
        For the results' attributes.
    text : str
        The study file as written (kept with the results).
    device : Device
        The absorber.
    vehicle : QuarterCar
        The car.
    law : Law
        The law (its gain and blend may be variables).
    road_class : str
        An ISO 8608 class.
    speed : float
        Vehicle speed [m/s] (may be a variable).
    space : DesignSpace
        The designs.
    metrics : tuple of str
        The results kept.
    constraints : dict of str to (float, float)
        Metric -> ``(min, max)`` [its unit]; ``stable`` -> ``(1, 1)``.
    minimize, maximize : tuple of str
        The objectives.
    base : str
        The directory its device and vehicle files are relative to.

    """

    name: str
    text: str
    device: Device
    vehicle: QuarterCar
    law: Law
    road_class: str
    speed: float
    space: DesignSpace
    metrics: tuple[str, ...]
    constraints: dict[str, tuple[float, float]]
    minimize: tuple[str, ...]
    maximize: tuple[str, ...]
    base: str = ""


def _table(data: dict[str, Any], key: str) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise InputError(f"{key} = {value!r} is not allowed: it is a table ({key} = {{ ... }})")
    return value


def _law(data: dict[str, Any]) -> Law:
    table = _table(data, "law")
    unknown = sorted(set(table) - {"name", "c_a", "alpha", "closure"})
    if unknown:
        raise InputError(
            f"law: unknown key {unknown[0]}; allowed keys are name, c_a, alpha, closure"
        )
    name = table.get("name", "viscous")
    if name not in LAWS:
        raise InputError(f"law.name = {name!r} is not allowed: {', '.join(LAWS)}")
    c_a = to_si("law.c_a", table.get("c_a", 0.0), Unit("N s/m", "N*s/m"))
    return Law(name, c_a, table.get("closure", "free-end"), float(table.get("alpha", 0.5)))


def _road(data: dict[str, Any]) -> tuple[str, float]:
    table = _table(data, "road")
    unknown = sorted(set(table) - {"class", "speed"})
    if unknown:
        raise InputError(f"road: unknown key {unknown[0]}; allowed keys are class, speed")
    road_class = table.get("class", "C")
    if not isinstance(road_class, str) or road_class.upper() not in CLASSES:
        raise InputError(f"road.class = {road_class!r} is not allowed: {', '.join(CLASSES)}")
    speed = to_si("road.speed", table.get("speed", 20.0), Unit("m/s", "m/s"))
    if not (math.isfinite(speed) and speed > 0):
        raise InputError(f"road.speed = {speed!r} m/s is not allowed: it must be > 0")
    return road_class.upper(), speed


def _names(where: str, value: Any) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise InputError(f"{where} = {value!r} is not allowed: give a list of metric names")
    unknown = [v for v in value if v not in _METRICS]
    if unknown:
        raise InputError(
            f"{where}: unknown metric {unknown[0]!r}; the metrics are {', '.join(_METRICS)}"
        )
    return tuple(value)


def _constraints(data: dict[str, Any]) -> dict[str, tuple[float, float]]:
    result = {}
    for name, bound in _table(data, "constraints").items():
        where = f"constraints.{name}"
        if name == "stable":
            if bound is not True:
                raise InputError(f"{where} = {bound!r} is not allowed: give stable = true")
            result[name] = (1.0, 1.0)
            continue
        if name not in METRIC_UNITS:
            raise InputError(f"{where}: unknown metric; the metrics are {', '.join(_METRICS)}")
        if not isinstance(bound, dict) or not bound or set(bound) - {"min", "max"}:
            raise InputError(f"{where} = {bound!r} is not allowed: give {{ max = ... }} or min")
        unit = METRIC_UNITS[name]
        pint = "dimensionless" if unit == "-" else unit.replace(" ", "*").replace("^", "**")
        low, high = (
            to_si(f"{where}.{side}", bound[side], Unit(unit, pint)) if side in bound else default
            for side, default in (("min", -math.inf), ("max", math.inf))
        )
        if not low <= high:
            raise InputError(f"{where}: min {low:g} exceeds max {high:g} {unit}")
        result[name] = (low, high)
    return result


def study_from_toml(text: str, source: str = "<string>", base: Path | None = None) -> Study:
    """Parse a study file.

    Parameters
    ----------
    text : str
        The file's text (module docstring).
    source : str
        Where it came from, for messages.
    base : pathlib.Path, optional
        The directory that device and vehicle file names are relative to.

    Returns
    -------
    Study
        The parsed study.

    Raises
    ------
    InputError
        For invalid TOML, an unknown key, a bad value, an objective or a
        constraint on a metric not kept; the message names the key.

    """
    data = parse_toml(text, source)
    try:
        unknown = sorted(set(data) - set(KEYS))
        if unknown:
            raise InputError(f"unknown key {unknown[0]}; a study's keys are {', '.join(KEYS)}")
        for key in ("device", "vehicle"):
            if not isinstance(data.get(key), str):
                raise InputError(f"{key} = {data.get(key)!r}: give a preset name or a file")

        def located(spec: str) -> str:
            path = Path(spec)
            return str(base / path) if base is not None and path.suffix == ".toml" else spec

        vehicle = load_vehicle(located(data["vehicle"]))
        if not isinstance(vehicle, QuarterCar):
            raise InputError(
                f"vehicle = {data['vehicle']!r}: the study engine takes a quarter car for now"
            )
        road_class, speed = _road(data)
        objectives = _table(data, "objectives")
        unknown = sorted(set(objectives) - {"minimize", "maximize"})
        if unknown:
            raise InputError(f"objectives: unknown key {unknown[0]}; give minimize, maximize")
        minimize = _names("objectives.minimize", objectives.get("minimize", []))
        maximize = _names("objectives.maximize", objectives.get("maximize", []))
        metrics = _names("metrics", data.get("metrics", list(_METRICS)))
        constraints = _constraints(data)
        missing = [m for m in (*minimize, *maximize, *constraints) if m not in metrics]
        if missing:
            raise InputError(
                f"{missing[0]} is constrained or sought but not kept: add it to metrics"
            )
        sample = data.get("sample")
        return Study(
            name=str(data.get("name", Path(source).stem)),
            text=text,
            device=load_device(located(data["device"])),
            vehicle=vehicle,
            law=_law(data),
            road_class=road_class,
            speed=speed,
            space=design_space(_table(data, "variables"), sample if sample else None),
            metrics=metrics,
            constraints=constraints,
            minimize=minimize,
            maximize=maximize,
            base="" if base is None else str(base),
        )
    except InputError as error:
        raise InputError(f"{source}: {error}") from None


def read_study(path: str | os.PathLike[str]) -> Study:
    """Read a study file.

    Parameters
    ----------
    path : str or path
        The study TOML file; device and vehicle files it names are relative
        to its directory.

    Returns
    -------
    Study
        The parsed study.

    """
    path = Path(path)
    return study_from_toml(read_text(path, "study"), str(path), path.parent)
