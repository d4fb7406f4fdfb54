"""Exact discretisation of a plant, and exact integrals over each step.

Between two samples ``t_k`` and ``t_k + h`` the input is held:

* ``"zoh"`` — zero-order hold: ``u(t) = u_k``;
* ``"foh"`` — first-order hold: ``u(t) = u_k + (u_{k+1} - u_k) (t - t_k)/h``,
  the straight line through the samples.

Both are the same linear system in ``z = [x; u; d]`` with ``u' = d/h`` and
``d' = 0`` (``d = u_{k+1} - u_k`` for the first-order hold, ``d = 0`` for
the zero-order hold), so one matrix exponential gives the exact update

    x_{k+1} = Phi x_k + G_u u_k + G_d d_k

and, by Van Loan's method, the exact integral over the step of every
quadratic form of ``w = [x; u]`` (the power terms, hence energies that
balance to rounding) and of every linear one (a displacement from a speed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import expm

from emdamper.errors import InputError
from emdamper.plant import Plant

__all__ = ["HOLDS", "Discrete", "discretize"]

Array = NDArray[np.float64]
HOLDS: tuple[str, ...] = ("zoh", "foh")


@dataclass(frozen=True)
class Discrete:
    """A plant sampled at step ``dt``.

    Attributes
    ----------
    dt : float
        Step [s].
    Phi, G_u, G_d : numpy.ndarray
        ``(..., n, n)``, ``(..., n, m)``, ``(..., n, m)``: the exact update.
    energy : dict of str to numpy.ndarray
        Per power term, ``W`` of shape ``(..., N, N)`` with ``N = n + 2 m``:
        the energy over a step is ``z_k^T W z_k`` [J].
    integral : numpy.ndarray
        ``(..., n + m, N)``: ``integral @ z_k`` is the integral of ``w`` over
        the step (its ``v_eq`` and ``v`` rows give ``x_eq`` and the stroke).

    """

    dt: float
    Phi: Array
    G_u: Array
    G_d: Array
    energy: dict[str, Array]
    integral: Array


def _augmented(plant: Plant, dt: float) -> Array:
    n, m = plant.n_states, plant.B.shape[-1]
    shape = plant.A.shape[:-2]
    M = np.zeros((*shape, n + 2 * m, n + 2 * m))
    M[..., :n, :n] = plant.A
    M[..., :n, n : n + m] = plant.B
    M[..., n : n + m, n + m :] = np.eye(m) / dt
    return M


def discretize(plant: Plant, dt: float, energy: bool = True) -> Discrete:
    """Sample ``plant`` at ``dt`` exactly (see the module docstring).

    Parameters
    ----------
    plant : Plant
        The continuous plant.
    dt : float
        Step [s], > 0.
    energy : bool
        Also compute the per-step energy forms (one more matrix exponential
        per power term).

    """
    if not (isinstance(dt, float | int) and np.isfinite(dt) and dt > 0):
        raise InputError(f"dt = {dt!r} s is not allowed: dt must be finite and > 0")
    dt = float(dt)
    n, m = plant.n_states, plant.B.shape[-1]
    size = n + 2 * m
    M = _augmented(plant, dt)
    E = expm(M * dt)
    Phi, G_u, G_d = E[..., :n, :n], E[..., :n, n : n + m], E[..., :n, n + m :]
    forms: dict[str, Array] = {}
    if energy:
        # Van Loan: expm([[-M^T, Q], [0, M]] h) has blocks F12 and F22 = e^{Mh};
        # F22^T F12 is the integral of e^{M^T t} Q e^{M t} over the step.
        Mt = np.swapaxes(M, -1, -2)
        for name, Q in plant.powers.items():
            Qz = np.zeros((*M.shape[:-2], size, size))
            Qz[..., : n + m, : n + m] = Q
            block = np.zeros((*M.shape[:-2], 2 * size, 2 * size))
            block[..., :size, :size] = -Mt
            block[..., :size, size:] = Qz
            block[..., size:, size:] = M
            F = expm(block * dt)
            W = np.swapaxes(F[..., size:, size:], -1, -2) @ F[..., :size, size:]
            forms[name] = 0.5 * (W + np.swapaxes(W, -1, -2))
    # The integral of e^{Mt} over the step: the top-right block of
    # expm([[M, I], [0, 0]] h).
    block = np.zeros((*M.shape[:-2], 2 * size, 2 * size))
    block[..., :size, :size] = M
    block[..., :size, size:] = np.eye(size)
    integral = expm(block * dt)[..., :size, size:][..., : n + m, :]
    return Discrete(dt=dt, Phi=Phi, G_u=G_u, G_d=G_d, energy=forms, integral=integral)
