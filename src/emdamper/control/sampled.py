"""A controller run by a computer: the sampled loop at a sample rate, and its stability.

An embedded controller reads its states every ``T = 1 / f_s`` and holds its
command until the next sample (zero-order hold). The car between samples is
exact: ``x[k+1] = Phi x[k] + Gamma u[k]`` with ``Phi = exp(A T)`` and
``Gamma = int_0^T exp(A t) dt B_u`` (``zoh``), and ``u[k] = F x[k]`` (the
controller's rows on that car, :func:`~emdamper.control.controller.feedback`)
closes it: the loop is stable when every eigenvalue of ``Phi + Gamma F``
lies inside the unit circle. The continuous loop's poles ``p`` map to about
``exp(p T)``: a sample rate well above the loop's fastest mode keeps them,
a slow one moves them out. A state-feedback gain has no dynamics of its
own, so it runs as it is at any rate; only the hold changes the loop.

An output-feedback controller has states of its own, discretised
(:meth:`~emdamper.control.controller.Controller.discretized`) by a
zero-order hold of what it reads or by the bilinear (Tustin) map:
``x_k[i+1] = A_d x_k[i] + B_d y[i]``, ``u[i] = C_d x_k[i] + D_d y[i]``
with ``y[i] = M x[i] + D u[i]``. With ``E = I - D_d D`` the commands are
``u = F_x x + F_k x_k``, ``[F_x, F_k] = E^-1 [D_d M, C_d]``, and the joint
update is ``[[Phi + Gamma F_x, Gamma F_k], [B_d (M + D F_x), A_d + B_d D F_k]]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from emdamper.control.controller import Controller, readings
from emdamper.control.plant import Element
from emdamper.display import Table
from emdamper.errors import InputError
from emdamper.vehicle.full_car import FullCar
from emdamper.vehicle.half_car import HalfCar
from emdamper.vehicle.quarter_car import QuarterCar

__all__ = ["SampledLoop", "sampled_loop"]


@dataclass(frozen=True, repr=False)
class SampledLoop:
    """The loop of a controller sampled at a rate, on a car and element.

    Attributes
    ----------
    sample_rate_hz : float
        ``f_s`` [Hz].
    Phi, Gamma : numpy.ndarray
        The car's discrete update, ``(n, n)`` and ``(n, m)``.
    gain : numpy.ndarray
        ``F``: ``u[k] = F z[k]`` [N per unit state] over the car's state and
        the controller's (none for a state feedback), ``(m, n + q)``.
    eigenvalues : numpy.ndarray of complex
        Of the joint update (``Phi + Gamma F`` for a state feedback).
    method : str
        How the controller was discretised (``zoh`` or ``tustin``).

    """

    sample_rate_hz: float
    Phi: NDArray[np.float64]
    Gamma: NDArray[np.float64]
    gain: NDArray[np.float64]
    eigenvalues: NDArray[np.complex128]
    method: str = "zoh"

    @property
    def spectral_radius(self) -> float:
        """The largest eigenvalue's modulus [-]: below 1 for a stable loop."""
        return float(np.max(np.abs(self.eigenvalues)))

    @property
    def stable(self) -> bool:
        """Whether every eigenvalue lies inside the unit circle."""
        return self.spectral_radius < 1.0

    def _table(self) -> Table:
        rows = [
            ("sample_rate_hz", self.sample_rate_hz, "Hz"),
            ("spectral_radius", self.spectral_radius, ""),
            ("stable", self.stable, ""),
        ]
        return Table("SampledLoop", rows)


def sampled_loop(
    controller: Controller,
    vehicle: QuarterCar | HalfCar | FullCar,
    element: Element,
    sample_rate_hz: float,
    rear: Element = None,
    method: str = "zoh",
) -> SampledLoop:
    """The controller's loop on a car when it runs at ``sample_rate_hz``.

    Parameters
    ----------
    controller : Controller
        The controller.
    vehicle : QuarterCar, HalfCar or FullCar
        The car (one design).
    element : Parameters, Device or "ideal"
        The element(s) it commands.
    sample_rate_hz : float
        The controller's sample rate [Hz], finite and > 0.
    rear : Parameters, Device or "ideal", optional
        A half car's rear element.
    method : {"zoh", "tustin"}
        How an output-feedback controller's states are discretised (a
        state feedback runs the same either way).

    Returns
    -------
    SampledLoop
        The discrete update, the gain, the eigenvalues and their verdict.

    Raises
    ------
    InputError
        For a sample rate that is not a finite number > 0, or a controller
        that cannot run on this car.

    """
    rate = float(sample_rate_hz)
    if not (math.isfinite(rate) and rate > 0.0):
        raise InputError(
            f"sample_rate_hz = {sample_rate_hz!r} Hz is not allowed: it must be a finite number > 0"
        )
    A_d, B_d, C_d, D_d = controller.discretized(rate, method)
    from scipy import signal  # (SciPy loads when a loop is sampled)

    model, M, D = readings(controller, vehicle, element, rear)
    assert model.commands is not None
    A, B = model.A, model.commands.B
    n, m = B.shape
    Phi, Gamma, *_ = signal.cont2discrete((A, B, np.eye(n), np.zeros((n, m))), 1.0 / rate, "zoh")
    E = np.eye(m) - D_d @ D
    if abs(np.linalg.det(E)) < 1e-12:
        raise InputError(
            "the controller's direct term closes an algebraic loop (I - D_d D is singular) "
            "on this car: it cannot run on it"
        )
    F = np.linalg.solve(E, np.hstack([D_d @ M, C_d]))
    F_x, F_k = F[:, :n], F[:, n:]
    joint = np.block([[Phi + Gamma @ F_x, Gamma @ F_k], [B_d @ (M + D @ F_x), A_d + B_d @ D @ F_k]])
    eigenvalues = np.linalg.eigvals(joint).astype(np.complex128)
    return SampledLoop(rate, Phi, Gamma, F, eigenvalues, method)
