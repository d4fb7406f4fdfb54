"""A batch of designs from one design's models: a car with several road inputs, swept.

The quarter car's builder takes a family of devices at once; a car whose
loop has several inputs (the full car) is built design by design, and
:func:`stack` joins the models, which share their structure, into one
:class:`~emdamper.vehicle.loop.RideModel` whose leading axes index the
designs, as a quarter car's batch does.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from emdamper.errors import InputError
from emdamper.simulation.forms import QuadraticForm
from emdamper.vehicle.loop import RideModel

__all__ = ["design", "stack"]


def design(item: Any, index: tuple[int, ...], shape: tuple[int, ...]) -> Any:
    """Design ``index`` of a batch of ``shape`` from a family that broadcasts to it.

    Parameters
    ----------
    item : object
        A family with ``shape`` and NumPy indexing (devices, cars), or
        anything else, which every design shares.
    index : tuple of int
        The design's place in the batch.
    shape : tuple of int
        The batch's shape.

    Returns
    -------
    object
        The family's member at that place, or ``item`` itself.

    """
    own = getattr(item, "shape", ())
    if not own or isinstance(item, np.ndarray):
        return item
    position = np.broadcast_to(np.arange(math.prod(own)).reshape(own), shape)[index]
    return item[np.unravel_index(int(position), own)]


def stack(models: Sequence[RideModel], shape: tuple[int, ...], vehicle: Any = None) -> RideModel:
    """Join one design's models, in C order over ``shape``, into a batch.

    Parameters
    ----------
    models : sequence of RideModel
        One per design, the same states, outputs and power forms each
        (the same car with one element design after another).
    shape : tuple of int
        The batch's shape; ``prod(shape) == len(models)``.
    vehicle : Vehicle, optional
        The family of cars the designs come from; the first model's car by
        default.

    Returns
    -------
    RideModel
        Every matrix, row and weight with the batch's leading axes; the
        static loads per design; the inputs and the two tracks' geometry of
        the first model; no open loop, commands or handling (a batch is for
        stationary analysis).

    Raises
    ------
    InputError
        When the models differ in their structure or their count is not
        the shape's.

    """
    first = models[0]
    if len(models) != int(np.prod(shape)):
        raise InputError(f"{len(models)} models do not fill a batch of shape {shape}")
    if any(m.A.shape != first.A.shape or m.outputs.keys() != first.outputs.keys() for m in models):
        raise InputError("the models of a batch must share their states and outputs")

    def joined(pick: Callable[[RideModel], Any]) -> Any:
        values = [np.asarray(pick(m), dtype=float) for m in models]
        return np.stack(values).reshape(*shape, *values[0].shape)

    def forms(pick: Callable[[RideModel], Any]) -> Any:
        form = pick(first)
        if form is None:
            return None
        terms = []
        for t, (_, a_first, b_first) in enumerate(form.terms):

            def part(j: int, t: int = t) -> Any:
                return joined(lambda m: pick(m).terms[t][j])

            a = part(1)
            terms.append((part(0), a, a if b_first is a_first else part(2)))
        return QuadraticForm(tuple(terms))

    def entry(name: str, key: str) -> Callable[[RideModel], Any]:
        return lambda m: getattr(m, name)[key]

    def table(name: str) -> dict[str, QuadraticForm]:
        return {k: forms(entry(name, k)) for k in getattr(first, name)}

    def output(key: str, j: int) -> Any:
        return joined(lambda m: m.outputs[key][j])

    return dataclasses.replace(
        first,
        A=joined(lambda m: m.A),
        B=joined(lambda m: m.B),
        outputs={k: (output(k, 0), output(k, 1)) for k in first.outputs},
        forms=table("forms"),
        harvest_form=forms(lambda m: m.harvest_form),
        electrical_forms=table("electrical_forms"),
        corner_powers=table("corner_powers"),
        energy_weights=None,
        open_loop=None,
        commands=None,
        handling=None,
        label=first.label,
        vehicle=first.vehicle if vehicle is None else vehicle,
        static_loads={k: joined(entry("static_loads", k)) for k in first.static_loads},
        warp=None if first.warp is None else joined(lambda m: m.warp),
        track_width=joined(lambda m: m.track_width),
    )
