"""The closed loop's frequency responses: transmissibilities from the road.

Each output of a :class:`~emdamper.vehicle.loop.RideModel` (body
acceleration, deflections, tyre load, forces) per unit road displacement,
``s H(s)`` of the loop's response to the road speed; a half car's rear
wheel meets the road ``L / V`` later, a factor ``e^{-j omega tau}``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.errors import InputError
from emdamper.vehicle.loop import RideModel

__all__ = [
    "QUANTITIES",
    "input_responses",
    "output_response",
    "response",
    "state_response",
    "transmissibility",
]

Array = NDArray[np.float64]

#: Transmissibility outputs and their units (per unit road displacement, the unit over m).
QUANTITIES = {
    "body_acceleration": "m/s^2",
    "suspension_deflection": "m",
    "tyre_deflection": "m",
    "dynamic_tyre_load": "N",
    "absorber_force": "N",
    "actuator_force": "N",
}


def transmissibility(
    model: RideModel, quantity: str, frequency_hz: ArrayLike, speed: float | None = None
) -> NDArray[np.complex128]:
    """Response of ``quantity`` per unit road displacement at ``frequency_hz``.

    ``H(s) = s sum_i (C (sI - A)^-1 B_i + D_i) e^{-s tau_i}``: the road
    displacement's derivative is the input, met at each delay
    ``tau_i = lags[i] / speed``.

    Parameters
    ----------
    model : RideModel
        The closed loop (one design or a batch).
    quantity : str
        One of ``model.outputs`` (:data:`QUANTITIES`, and a half car's
        ``_rear`` and pitch outputs).
    frequency_hz : array_like
        Frequencies [Hz].
    speed : float, optional
        Vehicle speed [m/s]; needed when the wheels meet the road apart (a
        half car), unused otherwise.

    Returns
    -------
    numpy.ndarray of complex
        [the quantity's unit per m of road], shape ``(f,)``, or ``(..., f)``
        for a batch of designs.

    """
    if quantity not in model.outputs:
        allowed = ", ".join(model.outputs)
        raise InputError(f"quantity = {quantity!r} is not allowed: use one of {allowed}")
    s = 2j * np.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    return np.asarray(s * response(model, quantity, frequency_hz, speed), dtype=np.complex128)


def state_response(
    model: RideModel, frequency_hz: ArrayLike, speed: float | None = None
) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """The state per unit road speed, delays included, and the inputs' delay factors.

    Parameters
    ----------
    model : RideModel
        The closed loop (one design or a batch).
    frequency_hz : array_like
        Frequencies [Hz].
    speed : float, optional
        Vehicle speed [m/s], for a model whose wheels meet the road apart.

    Returns
    -------
    x : numpy.ndarray of complex
        ``sum_i (sI - A)^-1 B_i e^{-s tau_i}`` [state unit per m/s of road
        speed], shape ``(..., f, n)`` (the leading axes those of a batch).
    delay : numpy.ndarray of complex
        ``e^{-s tau_i}``, shape ``(f, k)``.

    """
    per_input, delay = input_responses(model, frequency_hz, speed)
    return np.einsum("...fnk,fk->...fn", per_input, delay), delay


def input_responses(
    model: RideModel, frequency_hz: ArrayLike, speed: float | None = None
) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """The state per unit speed of each input column, and the inputs' delay factors.

    Parameters
    ----------
    model : RideModel
        The closed loop (one design or a batch).
    frequency_hz : array_like
        Frequencies [Hz].
    speed : float, optional
        Vehicle speed [m/s], for a model whose wheels meet the road apart.

    Returns
    -------
    per_input : numpy.ndarray of complex
        ``(sI - A)^-1 B`` [state unit per m/s], shape ``(..., f, n, k)``,
        without the delays.
    delay : numpy.ndarray of complex
        ``e^{-s tau_i}``, shape ``(f, k)``.

    """
    s = 2j * np.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    n, k = model.B.shape[-2:]
    # One (n, n) system per design and frequency: designs lead, frequencies next.
    M = s[:, None, None] * np.eye(n) - model.A[..., None, :, :]
    B = model.B[..., None, :, :] if model.B.ndim > 2 else model.B
    per_input = np.linalg.solve(M, np.broadcast_to(B, (*M.shape[:-1], k)))
    delay = np.exp(-s[:, None] * np.asarray(model.delays(speed))[None, :])
    return per_input, delay


def response(
    model: RideModel, quantity: str, frequency_hz: ArrayLike, speed: float | None = None
) -> NDArray[np.complex128]:
    """Response of ``quantity`` per unit road speed, delays included.

    Parameters
    ----------
    model : RideModel
        The closed loop (one design or a batch).
    quantity : str
        One of ``model.outputs``.
    frequency_hz : array_like
        Frequencies [Hz].
    speed : float, optional
        Vehicle speed [m/s], for a model whose wheels meet the road apart.

    Returns
    -------
    numpy.ndarray of complex
        [the quantity's unit per m/s of road speed], shape ``(..., f)``.

    """
    x, delay = state_response(model, frequency_hz, speed)
    return output_response(x, delay, *model.outputs[quantity])


def output_response(x: Any, delay: Any, C: Array, D: Array) -> NDArray[np.complex128]:
    """``C x + D . delay`` at each frequency, from :func:`state_response`'s two results.

    Parameters
    ----------
    x : numpy.ndarray of complex
        The state per unit road speed, shape ``(..., f, n)``.
    delay : numpy.ndarray of complex
        The inputs' delay factors, shape ``(f, k)``.
    C : numpy.ndarray
        The output's row over the state, shared ``(n,)`` or per design ``(..., n)``.
    D : numpy.ndarray
        Its direct terms per input, shared ``(k,)`` or per design ``(..., k)``.

    Returns
    -------
    numpy.ndarray of complex
        [the output's unit per m/s of road speed], shape ``(..., f)``.

    """
    direct = np.sum(delay * np.asarray(D)[..., None, :], axis=-1)
    return np.asarray(
        np.sum(x * np.asarray(C)[..., None, :], axis=-1) + direct, dtype=np.complex128
    )
