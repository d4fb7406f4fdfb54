"""Plants built and sampled once: the same device and step on another record reuse them.

Assembling a plant and its exact discretisation (block matrix exponentials)
costs a few hundred microseconds, several times the stepping of a record of
a thousand samples. A loop over records, a fit that simulates the same
candidate twice, or a notebook cell run again would pay it every call. So the
last few plants of small families are kept, keyed by the values (not the
identity) of everything they are built from, each with the discretisations
asked of it. Families of more than :data:`MAX_DEVICES` designs are built
afresh: their arrays are large and a sweep rarely repeats itself.
"""

from __future__ import annotations

import dataclasses
from collections import OrderedDict
from collections.abc import Hashable
from typing import Any

import numpy as np

from emdamper.machine import Machine
from emdamper.network import Closure
from emdamper.parameters import Parameters
from emdamper.simulation.discretization import Discrete, discretize
from emdamper.simulation.plant import Plant, build_plant

__all__ = ["MAX_DEVICES", "MAX_PLANTS", "clear", "prepared_discrete", "prepared_plant"]

#: Plants kept, the least recently used dropped first.
MAX_PLANTS = 16
#: The largest family whose plant is kept.
MAX_DEVICES = 1024

_plants: OrderedDict[Hashable, tuple[Plant, dict[Hashable, Discrete]]] = OrderedDict()


def _value_key(value: Any) -> Hashable:
    if isinstance(value, np.ndarray):
        return (value.shape, value.dtype.str, value.tobytes())
    plain: Hashable = value
    return plain


def _key(params: Parameters, rest: tuple[Any, ...]) -> Hashable | None:
    """The values a plant is built from, or None when it is not to be kept."""
    try:
        if int(np.prod(params.shape)) > MAX_DEVICES:
            return None
        fields = tuple(_value_key(getattr(params, f.name)) for f in dataclasses.fields(params))
        key = (fields, *rest)
        hash(key)
    except Exception:  # not a plain value: built afresh, and the builder judges it
        return None
    return key


def prepared_plant(
    params: Parameters,
    c_a: float,
    closure: Closure,
    machine: Machine | None,
    mode: str,
    fold_law: bool,
    R_ext: float | None,
) -> Plant:
    """:func:`~emdamper.simulation.plant.build_plant`, reusing a plant built from the same values.

    Parameters
    ----------
    params : Parameters
        The device(s).
    c_a : float
        Damping-law gain [N s/m].
    closure : {"free-end", "machine"}
        The speed the damping law feeds back.
    machine : Machine or None
        The electric machine, for ``mode`` ``current`` or ``shunt``.
    mode : {"ideal", "current", "shunt"}
        How the machine's force is made.
    fold_law : bool
        Whether the damping law is folded into the plant.
    R_ext : float or None
        The shunt's external resistance [ohm].

    All as for :func:`~emdamper.simulation.plant.build_plant`.

    Returns
    -------
    Plant
        Shared with earlier and later calls: not to be modified.

    """
    key = _key(params, (c_a, closure, machine, mode, fold_law, R_ext))
    if key is not None and key in _plants:
        _plants.move_to_end(key)
        return _plants[key][0]
    plant = build_plant(params, c_a, closure, machine, mode, fold_law=fold_law, R_ext=R_ext)
    if key is not None:
        _plants[key] = (plant, {})
        while len(_plants) > MAX_PLANTS:
            _plants.popitem(last=False)
    return plant


def prepared_discrete(
    plant: Plant,
    dt: float,
    energy: bool = True,
    integrals: bool = True,
    columns: slice | None = None,
) -> Discrete:
    """:func:`~emdamper.simulation.discretization.discretize`, once per kept plant and step.

    Parameters
    ----------
    plant : Plant
        A plant; only one from :func:`prepared_plant` has its
        discretisations kept.
    dt : float
        Step [s].
    energy, integrals : bool
        Also the per-step energy forms, and the integrals over a step.
    columns : slice or None
        Only these input columns.

    All as for :func:`~emdamper.simulation.discretization.discretize`.

    Returns
    -------
    Discrete
        Shared with other calls: not to be modified.

    """
    kept = next((sampled for p, sampled in _plants.values() if p is plant), None)
    if kept is None or not isinstance(dt, float | int):  # the sampler judges a bad step
        return discretize(plant, dt, energy=energy, integrals=integrals, columns=columns)
    span = None if columns is None else (columns.start, columns.stop, columns.step)
    key = (float(dt), energy, integrals, span)
    if key not in kept:
        kept[key] = discretize(plant, dt, energy=energy, integrals=integrals, columns=columns)
    discrete = kept[key]
    return discrete


def clear() -> None:
    """Forget every kept plant (their memory is freed when nothing else holds them)."""
    _plants.clear()
