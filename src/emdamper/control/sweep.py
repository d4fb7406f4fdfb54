"""A family of LQR designs over their weights: the ride's trade-off curve.

Each weight may be an array; they broadcast together, and every point is
one design on the same design model, run on the device: its comfort, road
holding, travel and power, for the trade-off between them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.control.controller import closed_loop
from emdamper.control.lqr import WEIGHTS, lqr
from emdamper.control.plant import generalized_plant
from emdamper.device import Device
from emdamper.display import Table
from emdamper.errors import InputError
from emdamper.parameters import Parameters
from emdamper.vehicle.full_car import FullCar
from emdamper.vehicle.half_car import HalfCar
from emdamper.vehicle.metrics import METRIC_UNITS, ride_metrics
from emdamper.vehicle.quarter_car import QuarterCar

__all__ = ["SWEPT_METRICS", "WeightSweep", "weight_sweep"]

#: The ride metrics a sweep keeps per design.
SWEPT_METRICS = (
    "weighted_body_acceleration_rms",
    "body_acceleration_rms",
    "suspension_deflection_rms",
    "tyre_deflection_rms",
    "dynamic_load_ratio",
    "actuator_force_rms",
    "mean_power_machine",
)


@dataclass(frozen=True, repr=False)
class WeightSweep:
    """Designs over a grid of weights, each run on the device.

    Attributes
    ----------
    design_model : str
        The model every design was made on.
    weights : dict of str to numpy.ndarray
        Each weight, broadcast to the sweep's shape (SI units).
    metrics : dict of str to numpy.ndarray
        :data:`SWEPT_METRICS` per design, on the device (NaN where its loop
        is unstable there).
    stable : numpy.ndarray of bool
        Whether each design's loop on the device is stable.

    """

    design_model: str
    weights: dict[str, NDArray[np.float64]]
    metrics: dict[str, NDArray[np.float64]]
    stable: NDArray[np.bool_]

    def _table(self) -> Table:
        rows: list[tuple[str, Any, str]] = [(k, v, "SI") for k, v in self.weights.items()]
        rows += [(k, v, METRIC_UNITS[k]) for k, v in self.metrics.items()]
        rows.append(("stable", self.stable, ""))
        return Table(f"WeightSweep on the {self.design_model} model", rows)


def weight_sweep(
    vehicle: QuarterCar | HalfCar | FullCar,
    device: Parameters | Device,
    weights: Mapping[str, ArrayLike],
    design_model: str = "absorber",
    road: str = "C",
    speed: float = 20.0,
    progress: Callable[[int, int], None] | None = None,
) -> WeightSweep:
    """Design an LQR for every combination of weights and run each on the device.

    Parameters
    ----------
    vehicle : QuarterCar, HalfCar or FullCar
        The car (one design).
    device : Parameters or Device
        The absorber at every corner, designed on and run on.
    weights : mapping of str to array_like
        The weights of :func:`~emdamper.control.lqr.lqr` [SI units, each on
        the square of its output]; arrays broadcast together.
    design_model : str
        The design model of every design.
    road : str
        ISO 8608 class of the ride metrics.
    speed : float
        Vehicle speed [m/s].
    progress : callable, optional
        Called as ``progress(done, total)`` after each design.

    Returns
    -------
    WeightSweep
        The weights, the metrics and the stability of every design.

    Raises
    ------
    InputError
        For weights that do not broadcast, or any design the weights make
        ill-posed.

    """
    for name in weights:
        if name not in WEIGHTS:
            raise InputError(
                f"weight {name!r} is not allowed: the weights are {', '.join(WEIGHTS)}"
            )
    try:
        grid = dict(
            zip(
                weights,
                np.broadcast_arrays(*(np.asarray(v, float) for v in weights.values())),
                strict=True,
            )
        )
    except ValueError:
        shapes = ", ".join(f"{k} {np.shape(v)}" for k, v in weights.items())
        raise InputError(f"the weights do not broadcast together: {shapes}") from None
    shape = next(iter(grid.values())).shape if grid else ()
    metrics = {k: np.full(shape, np.nan) for k in SWEPT_METRICS}
    stable = np.zeros(shape, dtype=bool)
    plant = generalized_plant(vehicle, device, design_model)
    element = device.parameters if isinstance(device, Device) else device
    total = int(np.prod(shape))
    for done, index in enumerate(np.ndindex(shape), start=1):
        controller = lqr(plant, {k: float(v[index]) for k, v in grid.items()})
        result = ride_metrics(closed_loop(controller, vehicle, element), road, speed)
        stable[index] = bool(result.stable)
        values = result.as_dict()
        for key in SWEPT_METRICS:
            metrics[key][index] = values[key]
        if progress is not None:
            progress(done, total)
    return WeightSweep(design_model, {k: v.copy() for k, v in grid.items()}, metrics, stable)
