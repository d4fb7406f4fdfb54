"""Design model versus real device: designs on several models, all run on the device.

A controller designed for an ideal force actuator promises a ride; through
the real absorber (its inertance, compliance and leakage between command and
suspension) it delivers another, with other margins. :func:`compare_designs`
designs one controller per design model (an LQR, or an output feedback
from the same sensors) with the same weights, runs each on the device in
the same car, and tabulates side by side: stability, the margins
at the actuator input, every ride metric and the machine's mean power. The
uncommanded absorber (``F_a = 0``) is the first row, the baseline.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from emdamper.comparison import format_number
from emdamper.control.controller import Controller, closed_loop
from emdamper.control.hinf import hinf
from emdamper.control.lqg import h2, lqg, road_intensity
from emdamper.control.lqr import DEFAULT_WEIGHTS, lqr
from emdamper.control.margins import stability_margins
from emdamper.control.plant import build_car, generalized_plant
from emdamper.device import Device
from emdamper.display import Displayed, Table
from emdamper.errors import InputError
from emdamper.parameters import Parameters
from emdamper.vehicle.full_car import FullCar
from emdamper.vehicle.half_car import HalfCar
from emdamper.vehicle.loop import RideModel
from emdamper.vehicle.metrics import METRIC_UNITS, ride_metrics
from emdamper.vehicle.quarter_car import QuarterCar

__all__ = ["COLUMNS", "DesignComparison", "compare_designs"]

#: The output-feedback designs by name (``lqr`` is the state feedback).
_SYNTHESES: dict[str, Any] = {"lqr": lqr, "lqg": lqg, "h2": h2, "hinf": hinf}

#: The table's columns after the design model, with their units.
COLUMNS: dict[str, str] = {
    "stable_on_design_model": "",
    "stable_on_device": "",
    "promised_weighted_body_acceleration_rms": METRIC_UNITS["weighted_body_acceleration_rms"],
    "gain_margin_db": "dB",
    "phase_margin_deg": "deg",
    "weighted_body_acceleration_rms": METRIC_UNITS["weighted_body_acceleration_rms"],
    "body_acceleration_rms": METRIC_UNITS["body_acceleration_rms"],
    "suspension_deflection_rms": METRIC_UNITS["suspension_deflection_rms"],
    "dynamic_load_ratio": METRIC_UNITS["dynamic_load_ratio"],
    "actuator_force_rms": METRIC_UNITS["actuator_force_rms"],
    "mean_power_machine": METRIC_UNITS["mean_power_machine"],
}


@dataclass(frozen=True, repr=False)
class DesignComparison(Displayed):
    """Designs on several models, each run on the real device.

    Attributes
    ----------
    device : str
        The device's name.
    rows : dict of str to dict
        By design (``uncommanded`` first, then each design model): the
        values of :data:`COLUMNS` (NaN where a loop is unstable or a margin
        does not apply). ``promised_weighted_body_acceleration_rms`` is
        the design's own expectation, on its design model when that is a
        car (``ideal``, ``absorber``; NaN for ``first-order``).
    loops : dict of str to RideModel
        The same keys: each design's closed loop on the device.
    unstable_modes : dict of str to list
        The unstable modes of the loops that have some (frequency, growth).
    road, speed : str, float
        The road class and speed [m/s] of the metrics.

    """

    device: str
    rows: dict[str, dict[str, float | bool]]
    loops: dict[str, RideModel]
    unstable_modes: dict[str, list[dict[str, float]]]
    road: str
    speed: float

    def _table(self) -> Table:
        entries: list[tuple[str, Any, str]] = []
        for name, row in self.rows.items():
            entries += [(f"{name}: {k}", v, COLUMNS[k]) for k, v in row.items()]
        return Table(f"Designs run on {self.device}", entries)

    def to_markdown(self) -> str:
        """The table as Markdown, one row per design.

        Returns
        -------
        str
            A Markdown table with a unit line under the header.

        """
        header = "| design | " + " | ".join(COLUMNS) + " |"
        units = "| | " + " | ".join(COLUMNS.values()) + " |"
        rule = "|---" * (len(COLUMNS) + 1) + "|"
        body = [
            f"| {name} | " + " | ".join(format_number(row[k]) for k in COLUMNS) + " |"
            for name, row in self.rows.items()
        ]
        return "\n".join([header, rule, units, *body]) + "\n"


def _row(
    loop: RideModel,
    road: str,
    speed: float,
    method: str,
    stable_design: bool,
    margins: tuple[float, float],
    promised: float,
) -> tuple[dict[str, float | bool], list[dict[str, float]]]:
    metrics = ride_metrics(loop, road, speed, method=method)
    values = metrics.as_dict()
    row: dict[str, float | bool] = {
        "stable_on_design_model": stable_design,
        "stable_on_device": bool(metrics.stable),
        "promised_weighted_body_acceleration_rms": promised,
        "gain_margin_db": margins[0],
        "phase_margin_deg": margins[1],
    }
    for key in list(COLUMNS)[5:]:
        row[key] = float(values[key])
    return row, list(values.get("unstable_modes", []))


def _promised(
    controller: Controller,
    vehicle: QuarterCar | HalfCar | FullCar,
    device: Parameters,
    model: str,
    road: str,
    speed: float,
    method: str,
) -> float:
    # What the design expects: its weighted acceleration on its own model,
    # where that model is a car (an ideal actuator, the device itself).
    if model not in ("ideal", "absorber"):
        return math.nan
    element: Parameters | str = "ideal" if model == "ideal" else device
    metrics = ride_metrics(closed_loop(controller, vehicle, element), road, speed, method=method)
    return float(metrics.weighted_body_acceleration_rms)


def compare_designs(
    vehicle: QuarterCar | HalfCar | FullCar,
    device: Parameters | Device,
    design_models: Sequence[str] = ("ideal", "first-order:10", "absorber"),
    weights: Mapping[str, float] = DEFAULT_WEIGHTS,
    road: str = "C",
    speed: float = 20.0,
    method: str = "auto",
    synthesis: str = "lqr",
    sensors: tuple[str, ...] = ("body_acceleration", "suspension_deflection"),
) -> DesignComparison:
    """Design a controller on each model and run every design on the device.

    Parameters
    ----------
    vehicle : QuarterCar, HalfCar or FullCar
        The car (one design).
    device : Parameters or Device
        The real absorber, at every corner.
    design_models : sequence of str
        The design models (:mod:`emdamper.control.plant`).
    weights : mapping of str to float
        The LQR weights [SI units, each on the square of its output]
        (:func:`~emdamper.control.lqr.lqr`), the same for every design.
    road : str
        ISO 8608 class of the ride metrics.
    speed : float
        Vehicle speed [m/s].
    method : str
        The route of the ride metrics
        (:func:`~emdamper.vehicle.metrics.ride_metrics`).
    synthesis : {"lqr", "lqg", "h2", "hinf"}
        The design: full-state feedback, or output feedback from
        ``sensors`` with their default noise and the road's intensity
        (:mod:`emdamper.control.lqg`, :mod:`emdamper.control.hinf`).
    sensors : tuple of str
        What an output feedback reads.

    Returns
    -------
    DesignComparison
        The table, the loops and any unstable modes.

    Raises
    ------
    InputError
        For an unknown synthesis, or bad input to it.

    """
    if synthesis not in _SYNTHESES:
        raise InputError(f"synthesis = {synthesis!r} is not allowed: use {', '.join(_SYNTHESES)}")
    name = device.name if isinstance(device, Device) else "the device"
    params = device.parameters if isinstance(device, Device) else device
    rows, loops, unstable = {}, {}, {}
    baseline = build_car(vehicle, params, params)
    loops["uncommanded"] = baseline
    rows["uncommanded"], _ = _row(
        baseline, road, speed, method, True, (math.nan, math.nan), math.nan
    )
    for model in design_models:
        plant = generalized_plant(vehicle, device, model)
        if synthesis == "lqr":
            controller = lqr(plant, weights)
        else:
            design = _SYNTHESES[synthesis]
            controller = design(plant, weights, sensors, None, road_intensity(road, speed))
        loop = closed_loop(controller, vehicle, params, label=model)
        margins = stability_margins(controller, vehicle, params)
        worst = (min(margins.gain_margin_db, key=abs), min(margins.phase_margin_deg, key=abs))
        promised = _promised(controller, vehicle, params, model, road, speed, method)
        rows[model], modes = _row(loop, road, speed, method, controller.stable, worst, promised)
        loops[model] = loop
        if modes:
            unstable[model] = modes
    return DesignComparison(
        device=name, rows=rows, loops=loops, unstable_modes=unstable, road=road, speed=speed
    )
