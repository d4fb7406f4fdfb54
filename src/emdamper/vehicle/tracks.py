"""A car on two tracks: the model, route and coherence each stationary analysis takes.

Identical tracks never move the road's warp, so the loop restricted
without it (:meth:`~emdamper.vehicle.loop.RideModel.on_one_track`) takes
every route; tracks that differ take the spectral route with their
coherence (:func:`~emdamper.vehicle.road.track_coherence`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.vehicle.loop import RideModel
from emdamper.vehicle.road import COHERENCES, track_coherence

__all__ = ["on_tracks"]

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
        return model.on_one_track(), method, None
    if method not in ("auto", "spectral"):
        raise InputError(
            f"method = {method!r} cannot take coherence = {coherence!r}: "
            "two tracks that differ take the spectral route"
        )
    width = model.track_width
    return model, "spectral", lambda f: track_coherence(f / speed, width, coherence, w)
