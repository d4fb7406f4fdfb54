"""A car on two tracks: the model, route and coherence each stationary analysis takes.

Identical tracks never move the road's warp, so the loop restricted
without it (:func:`on_one_track`) takes
every route; tracks that differ take the spectral route with their
coherence (:func:`~emdamper.vehicle.road.track_coherence`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.vehicle.loop import RideModel
from emdamper.vehicle.road import COHERENCES, track_coherence

__all__ = ["on_one_track", "on_tracks"]

Array = NDArray[np.float64]


def on_tracks(
    model: RideModel, coherence: str, method: str, speed: float, w: float
) -> tuple[RideModel, str, Callable[[Array], Array] | None]:
    """The model, the route and the coherence function a stationary analysis takes.

    Parameters
    ----------
    model : RideModel
        The closed loop.
    coherence : {"identical", "independent", "isotropic"}
        How a full car's tracks relate.
    method : str
        The route asked for (``auto`` included).
    speed : float
        Vehicle speed [m/s].
    w : float
        The road's waviness [-].

    Returns
    -------
    model : RideModel
        The model itself, or on identical tracks its restriction without
        the road's warp.
    method : str
        The route: ``spectral`` for tracks that differ, else ``method``.
    coherence : callable or None
        The tracks' coherence [-] at frequencies [Hz], None for identical
        tracks or a car on one track.

    Raises
    ------
    InputError
        For an unknown coherence, tracks that differ under a car on one
        track, or a route other than the spectral one for tracks that differ.

    """
    if coherence not in COHERENCES:
        raise InputError(f"coherence = {coherence!r} is not allowed: {', '.join(COHERENCES)}")
    if not model.tracks:
        if coherence != "identical":
            raise InputError(
                f"coherence = {coherence!r} needs a car on two tracks (a full car): "
                "this one has one road under every wheel"
            )
        return model, method, None
    if coherence == "identical":
        return on_one_track(model), method, None
    if method not in ("auto", "spectral"):
        raise InputError(
            f"method = {method!r} cannot take coherence = {coherence!r}: "
            "two tracks that differ take the spectral route"
        )
    width = model.track_width
    return model, "spectral", lambda f: track_coherence(f / speed, width, coherence, w)


def on_one_track(model: RideModel) -> RideModel:
    """The model for identical left and right tracks, the road's warp left out.

    Each axle's two columns, one road, have warps that cancel: the state
    stays where ``l x = 0``, and ``x = N y`` (``N`` orthonormal there)
    is exact, with the car's poles only: the Lyapunov routes apply.

    Parameters
    ----------
    model : RideModel
        The closed loop (one design).

    Returns
    -------
    RideModel
        ``(n - 1)`` states, the same inputs, outputs and powers; no state
        names, open loop or commands. Itself for a model on one track.

    """
    if not model.tracks:
        return model
    N = model.car_space
    harvest = model.harvest_form
    return dataclasses.replace(
        model,
        A=N.T @ model.A @ N,
        B=N.T @ model.B,
        outputs={name: (C @ N, D) for name, (C, D) in model.outputs.items()},
        forms={name: form.substituted(N) for name, form in model.forms.items()},
        harvest_form=None if harvest is None else harvest.substituted(N),
        electrical_forms={k: f.substituted(N) for k, f in model.electrical_forms.items()},
        corner_powers={k: f.substituted(N) for k, f in model.corner_powers.items()},
        energy_weights=None,
        open_loop=None,
        state_names=(),
        commands=None,
        tracks=(),
        track_width=0.0,
        warp=None,
        handling=None,
    )
