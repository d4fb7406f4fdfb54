"""Exact discretisation of a plant, and exact integrals over each step.

Between two samples ``t_k`` and ``t_k + h`` the input is held:

* ``"zoh"`` — zero-order hold: ``u(t) = u_k``;
* ``"foh"`` — first-order hold: ``u(t) = u_k + (u_{k+1} - u_k) (t - t_k)/h``,
  the straight line through the samples.

Both are the same linear system in ``z = [x; u; d]`` with ``u' = d/h`` and
``d' = 0`` (``d = u_{k+1} - u_k`` for the first-order hold, ``d = 0`` for
the zero-order hold), so one matrix exponential gives the exact update ::

    x_{k+1} = Phi x_k + G_u u_k + G_d d_k

and, by Van Loan's method, the exact integral over the step of every
quadratic form of ``w = [x; u]`` (the power terms, hence energies that
balance to rounding) and of every linear one (a displacement from a speed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.simulation.plant import Plant

__all__ = ["HOLDS", "Discrete", "discretize"]

Array = NDArray[np.float64]
#: How inputs are held between samples: zero-order or first-order hold.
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
    integral : numpy.ndarray or None
        ``(..., n + m, N)``: ``integral @ z_k`` is the integral of ``w`` over
        the step (its ``v_eq`` and ``v`` rows give ``x_eq`` and the stroke).

    """

    dt: float
    Phi: Array
    G_u: Array
    G_d: Array
    energy: dict[str, Array]
    integral: Array | None

    def flat(self) -> tuple[Array, Array, Array]:
        """The update's matrices for the kernels.

        Returns
        -------
        Phi, G_u, G_d : numpy.ndarray
            Device axes flattened into one and made contiguous:
            ``(devices, n, n)``, ``(devices, n, m)``, ``(devices, n, m)``.

        """
        return tuple(  # type: ignore[return-value]
            np.ascontiguousarray(a.reshape(-1, *a.shape[-2:]))
            for a in (self.Phi, self.G_u, self.G_d)
        )


def _augmented(B: Array, A: Array, dt: float) -> Array:
    n, m = A.shape[-1], B.shape[-1]
    M = np.zeros((*A.shape[:-2], n + 2 * m, n + 2 * m))
    M[..., :n, :n] = A
    M[..., :n, n : n + m] = B
    M[..., n : n + m, n + m :] = np.eye(m) / dt
    return M


def _exponential(X: Array) -> Array:
    """``e^X`` for a batch of matrices whose diagonal blocks have norm <= 1/2.

    A Taylor series of degree 18, by Horner's rule in batched products: its
    remainder is below ``0.5^19 / 19!`` (about 1e-23) of the terms. Blocks
    above the diagonal (Van Loan's ``Q``, the identity of an integral) enter
    each term once, so their size does not slow the convergence. Used instead
    of ``scipy.linalg.expm`` because that one loops over a batch in Python.
    """
    eye = np.broadcast_to(np.eye(X.shape[-1]), X.shape)
    E = eye
    for k in range(18, 0, -1):
        E = eye + (X @ E) / k
    return np.asarray(E)


def discretize(
    plant: Plant,
    dt: float,
    energy: bool = True,
    integrals: bool = True,
    columns: slice | None = None,
) -> Discrete:
    """Sample ``plant`` at ``dt`` exactly (see the module docstring).

    Parameters
    ----------
    plant : Plant
        The continuous plant.
    dt : float
        Step [s], > 0.
    energy : bool
        Also compute the per-step energy forms (one more block exponential
        per power term).
    integrals : bool
        Also compute the integral of ``w`` over a step (``x_eq``, stroke).
    columns : slice, optional
        Only these input columns (the fast path drives the speed alone); the
        energy forms need them all.

    Returns
    -------
    Discrete

    """
    if not (isinstance(dt, float | int) and np.isfinite(dt) and dt > 0):
        raise InputError(f"dt = {dt!r} s is not allowed: dt must be finite and > 0")
    dt = float(dt)
    B = plant.B if columns is None else plant.B[..., columns]
    if energy and B.shape[-1] != plant.B.shape[-1]:
        raise ValueError("the energy forms need every input column")
    n, m = plant.n_states, B.shape[-1]
    size = n + 2 * m
    # Work in energy-normalised states x~ = x sqrt(2 S_ii), where the stored
    # energy is |x~|^2 / 2: a stiff compliance's deflection and a mass's
    # speed then have comparable sizes, which keeps the integrals below
    # accurate to rounding instead of to the states' scale ratio.
    weights = np.diagonal(plant.stored, axis1=-2, axis2=-1)
    scale = np.where(weights > 0, np.sqrt(2.0 * np.where(weights > 0, weights, 1.0)), 1.0)
    z_scale = np.concatenate([scale, np.ones((*scale.shape[:-1], 2 * m))], axis=-1)
    M = _augmented(B, plant.A, dt) * z_scale[..., :, None] / z_scale[..., None, :]
    # Exponentials and integrals over tau = h / 2^k with |M| tau <= 1/2, then
    # doubling back to h. Van Loan's block holds e^{-M^T t}, which grows like
    # e^{|lambda| t} for a stiff device; doubling only multiplies stable
    # exponentials:
    #   E(2 tau) = E(tau)^2,  I(2 tau) = I(tau) + E(tau) I(tau),
    #   W(2 tau) = W(tau) + E(tau)^T W(tau) E(tau).
    # Each device of a family takes its own number of doublings: a benign
    # device beside a stiff one keeps the accuracy it has alone.
    norm = np.linalg.norm(M, ord=1, axis=(-2, -1)) * dt
    doublings = np.ceil(np.log2(np.maximum(norm, 0.5) / 0.5)).astype(np.int64)
    tau = (dt / 2.0**doublings)[..., None, None]
    width = 2 * size if integrals else size
    block = np.zeros((*M.shape[:-2], width, width))
    block[..., :size, :size] = M * tau
    if integrals:
        block[..., :size, size:] = np.eye(size) * tau
    first = _exponential(block)
    step = first[..., :size, :size]
    integral = first[..., :size, size:] if integrals else None
    forms: dict[str, Array] = {}
    if energy:
        Mt = np.swapaxes(M, -1, -2)
        for name, Q in plant.powers.items():
            Qz = np.zeros((*M.shape[:-2], size, size))
            Qz[..., : n + m, : n + m] = Q
            Qz = Qz / z_scale[..., :, None] / z_scale[..., None, :]
            block = np.zeros((*M.shape[:-2], 2 * size, 2 * size))
            block[..., :size, :size] = -Mt * tau
            block[..., :size, size:] = Qz * tau
            block[..., size:, size:] = M * tau
            F = _exponential(block)
            forms[name] = np.swapaxes(F[..., size:, size:], -1, -2) @ F[..., :size, size:]
    for k in range(int(np.max(doublings, initial=0))):
        active = (doublings > k)[..., None, None]
        step_t = np.swapaxes(step, -1, -2)
        forms = {name: np.where(active, W + step_t @ W @ step, W) for name, W in forms.items()}
        if integral is not None:
            integral = np.where(active, integral + step @ integral, integral)
        step = np.where(active, step @ step, step)
    # Back to the plant's coordinates: z~ = z * z_scale.
    outer = z_scale[..., :, None] * z_scale[..., None, :]
    forms = {k: 0.5 * (W + np.swapaxes(W, -1, -2)) * outer for k, W in forms.items()}
    step = step * z_scale[..., None, :] / z_scale[..., :, None]
    if integral is not None:
        integral = (integral * z_scale[..., None, :] / z_scale[..., :, None])[..., : n + m, :]
    # The update comes from the same recursion as the energies, so that the
    # two are consistent to rounding even for stiff devices.
    Phi, G_u, G_d = step[..., :n, :n], step[..., :n, n : n + m], step[..., :n, n + m :]
    return Discrete(dt=dt, Phi=Phi, G_u=G_u, G_d=G_d, energy=forms, integral=integral)
