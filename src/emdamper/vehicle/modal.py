"""Modal laws of the full car: its body's heave, pitch and roll, each damped with its own gain.

A modal skyhook asks the body for the forces ``w = -(c_h v_z, c_p omega_y,
c_r omega_x)`` and shares them among the four corners; each corner's law is
then a state feedback of the full car's loop.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from emdamper.errors import InputError
from emdamper.machine import Machine
from emdamper.parameters import validate_non_negative
from emdamper.vehicle.full_car import FullCar
from emdamper.vehicle.full_ride import Element, build_full_ride
from emdamper.vehicle.loop import Law

__all__ = ["modal_skyhook"]


def modal_skyhook(
    car: FullCar,
    elements: Element | Sequence[Element],
    heave: float = 0.0,
    pitch: float = 0.0,
    roll: float = 0.0,
    machine: Machine | None = None,
    mode: str = "ideal",
) -> list[Law]:
    """The four corners' laws of a modal skyhook: the body's heave, pitch and roll damped apart.

    The body's modal forces ``w = -(c_h v_z, c_p omega_y, c_r omega_x)``
    are shared by the corners at least cost, ``f = R (R^T R)^-1 w`` with
    ``R``'s rows ``(1, x_i, y_i)``: the corners' forces then add up to
    exactly ``w`` (``R^T f = w``). Each corner's law is a state feedback
    (``Law("feedback")``) of the model
    :func:`~emdamper.vehicle.full_ride.build_full_ride` builds with
    the same ``elements``, ``machine`` and ``mode``.

    Parameters
    ----------
    car : FullCar
        The vehicle.
    elements : Parameters, Device, "ideal", or four of them
        The elements, as for
        :func:`~emdamper.vehicle.full_ride.build_full_ride` (each corner needs one).
    heave : float
        ``c_h`` [N s/m], >= 0.
    pitch, roll : float
        ``c_p`` and ``c_r`` [N m s/rad], >= 0.
    machine : Machine, optional
        As for :func:`~emdamper.vehicle.full_ride.build_full_ride`.
    mode : {"ideal", "current", "shunt"}
        As for :func:`~emdamper.vehicle.full_ride.build_full_ride`.

    Returns
    -------
    list of Law
        One per corner, in the order of :data:`~emdamper.vehicle.full_car.CORNERS`.

    Raises
    ------
    InputError
        For a negative gain or a corner without an element.

    """
    gains = [
        float(validate_non_negative(name, value, unit))
        for name, value, unit in (
            ("heave", heave, "N s/m"),
            ("pitch", pitch, "N m s/rad"),
            ("roll", roll, "N m s/rad"),
        )
    ]
    if any(
        e is None for e in (list(elements) if isinstance(elements, list | tuple) else [elements])
    ):
        raise InputError("a modal skyhook needs a force element at every corner")
    probe = build_full_ride(car, elements, machine=machine, mode=mode)
    n = probe.A.shape[0]
    body = [probe.state_names.index(name) for name in ("heave_speed", "pitch_rate", "roll_rate")]
    R = np.array([[1.0, x, y] for x, y in car.positions])
    share = R @ np.linalg.inv(R.T @ R)
    laws = []
    for i in range(4):
        row = np.zeros(n)
        for state, gain, weight in zip(body, gains, share[i], strict=True):
            row[state] = -gain * weight
        laws.append(Law("feedback", row=tuple(row)))
    return laws
