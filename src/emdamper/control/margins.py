"""Classical stability margins of a controller at the actuator input, on a real car.

The loop is broken at the commands. On the car and element the controller
runs on (with its laws at zero, ``x' = A x + B_u u``), the controller reads
its design states or sensors as ``M x + D u``
(:func:`~emdamper.control.controller.readings`) and answers through its own
transfer function ``K(s) = C_k (sI - A_k)^-1 B_k + D_k`` (a state feedback:
``K(s) = -K``), so the loop's return ratio is

    L(s) = -K(s) (M (sI - A)^-1 B_u + D).

With several commands each channel is broken in turn with the others
closed (loop-at-a-time): ``l_i = L_ii - L_io (I + L_oo)^-1 L_oi``. Its gain
margin is ``1 / |l_i|`` where the phase crosses -180 deg (the smallest of
them: the factor by which the loop gain may grow or shrink before the loop
goes unstable is the one nearest 1), its phase margin ``180 + arg l_i``
where ``|l_i| = 1`` (the smallest in size). The crossings are found on a
log grid and refined by Brent's method on the exact return ratio.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.control.controller import Controller, readings
from emdamper.control.plant import Element
from emdamper.display import Displayed, Table
from emdamper.errors import InputError
from emdamper.vehicle.full_car import FullCar
from emdamper.vehicle.half_car import HalfCar
from emdamper.vehicle.loop import RideModel
from emdamper.vehicle.quarter_car import QuarterCar

__all__ = ["Margins", "return_ratio", "stability_margins"]

Array = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class Margins(Displayed):
    """Loop-at-a-time classical margins, one entry per command.

    Attributes
    ----------
    commands : tuple of str
        The commands, in order.
    gain_margin : tuple of float
        Per command, the factor [1] on its loop gain that brings the loop to
        the stability boundary, the one nearest 1 (inf when the phase never
        crosses -180 deg; below 1 when shrinking the gain destabilises).
    phase_margin_deg : tuple of float
        Per command, the smallest phase margin [deg] (inf when ``|l|``
        never crosses 1).
    phase_crossover_hz, gain_crossover_hz : tuple of float
        Where each margin is taken [Hz] (NaN when it is infinite).
    disk_margin : tuple of float, optional
        Per command, the balanced disk margin ``alpha = 1 / max |S - 1/2|``
        [1] with ``S = 1 / (1 + l)`` (Seiler, Packard and Gahinet, 2020): the
        loop stays stable for every simultaneous change of gain and phase
        inside the disk it defines. NaN when not computed.

    """

    commands: tuple[str, ...]
    gain_margin: tuple[float, ...]
    phase_margin_deg: tuple[float, ...]
    phase_crossover_hz: tuple[float, ...]
    gain_crossover_hz: tuple[float, ...]
    disk_margin: tuple[float, ...] = ()

    @property
    def gain_margin_db(self) -> tuple[float, ...]:
        """The gain margins in decibels [dB]."""
        return tuple(20.0 * math.log10(g) for g in self.gain_margin)

    @property
    def disk_gain_margin_db(self) -> tuple[float, ...]:
        """The gain change the disk margin guarantees, ``(2 + alpha) / (2 - alpha)`` [dB]."""
        return tuple(
            20.0 * math.log10((2.0 + a) / (2.0 - a)) if a < 2.0 else math.inf
            for a in self.disk_margin
        )

    @property
    def disk_phase_margin_deg(self) -> tuple[float, ...]:
        """The phase change the disk margin guarantees, ``2 atan(alpha / 2)`` [deg]."""
        return tuple(math.degrees(2.0 * math.atan(a / 2.0)) for a in self.disk_margin)

    def as_dict(self) -> dict[str, dict[str, float]]:
        """The margins by command, as plain Python values.

        Returns
        -------
        dict
            Command -> ``gain_margin``, ``gain_margin_db``,
            ``phase_margin_deg``, ``phase_crossover_hz``,
            ``gain_crossover_hz``, ``disk_margin``, ``disk_gain_margin_db``,
            ``disk_phase_margin_deg``.

        """
        return {
            name: {
                "gain_margin": self.gain_margin[i],
                "gain_margin_db": self.gain_margin_db[i],
                "phase_margin_deg": self.phase_margin_deg[i],
                "phase_crossover_hz": self.phase_crossover_hz[i],
                "gain_crossover_hz": self.gain_crossover_hz[i],
                "disk_margin": self.disk_margin[i] if self.disk_margin else math.nan,
                "disk_gain_margin_db": (
                    self.disk_gain_margin_db[i] if self.disk_margin else math.nan
                ),
                "disk_phase_margin_deg": (
                    self.disk_phase_margin_deg[i] if self.disk_margin else math.nan
                ),
            }
            for i, name in enumerate(self.commands)
        }

    def _table(self) -> Table:
        rows = []
        for i, name in enumerate(self.commands):
            rows += [
                (f"{name} gain_margin_db", self.gain_margin_db[i], "dB"),
                (f"{name} phase_margin_deg", self.phase_margin_deg[i], "deg"),
            ]
            if self.disk_margin:
                rows.append((f"{name} disk_margin", self.disk_margin[i], ""))
        return Table("Margins at the actuator input (loop at a time)", rows)


#: The condition number of the modes' matrix up to which the return ratio is
#: summed over the modes (its relative error is about this times 1e-16).
_MODAL_CONDITION = 1e8


def _plant_response(
    model: RideModel, M: Array, D: Array
) -> Callable[[NDArray[np.complex128]], NDArray[np.complex128]]:
    # G(s) = M (sI - A)^-1 B + D at an array of s: in the loop's modes,
    # sum_k R_k / (s - lambda_k) + D (a few operations per frequency), or
    # by a solve per frequency when the modes are too close to a defective
    # matrix for that to be accurate.
    assert model.commands is not None
    A, B = model.A, model.commands.B
    n = A.shape[0]
    poles, V = np.linalg.eig(A)
    if np.linalg.cond(V) < _MODAL_CONDITION:
        left = M @ V  # (p, n)
        right = np.linalg.solve(V, B)  # (n, m)
        residues = left.T[:, :, None] * right[:, None, :]  # (n, p, m)

        def modal(s: NDArray[np.complex128]) -> NDArray[np.complex128]:
            weights = 1.0 / (np.asarray(s, dtype=complex)[..., None] - poles)
            return np.asarray(np.tensordot(weights, residues, axes=1) + D, dtype=np.complex128)

        return modal

    def solved(s: NDArray[np.complex128]) -> NDArray[np.complex128]:
        s = np.asarray(s, dtype=complex)[..., None, None]
        X = np.linalg.solve(s * np.eye(n) - A, np.broadcast_to(B, (*s.shape[:-2], *B.shape)))
        return np.asarray(M @ X + D, dtype=np.complex128)

    return solved


def _ratio(
    model: RideModel, M: Array, D: Array, controller: Controller
) -> Callable[[NDArray[np.complex128]], NDArray[np.complex128]]:
    # L(s) = -K(s) G(s): the controller K(s) = C_k (sI - A_k)^-1 B_k + D_k
    # answers what it reads, G(s) u (a state feedback: K(s) = -K).
    G = _plant_response(model, M, D)
    A_k, B_k, C_k, D_k = controller.realization()
    q = A_k.shape[0]

    def ratio(s: NDArray[np.complex128]) -> NDArray[np.complex128]:
        s = np.asarray(s, dtype=complex)
        K = np.broadcast_to(D_k, (*s.shape, *D_k.shape)).astype(complex)
        if q:
            X = np.linalg.solve(
                s[..., None, None] * np.eye(q) - A_k,
                np.broadcast_to(B_k, (*s.shape, *B_k.shape)),
            )
            K = K + C_k @ X
        return np.asarray(-(K @ G(s)), dtype=np.complex128)

    return ratio


def return_ratio(
    controller: Controller,
    vehicle: QuarterCar | HalfCar | FullCar,
    element: Element,
    s: ArrayLike,
    rear: Element = None,
) -> NDArray[np.complex128]:
    """The loop's return ratio at the actuator input, ``L(s) = -K(s) G(s)``.

    ``G(s) = M (sI - A)^-1 B_u + D`` is what the controller reads per unit
    command, ``K(s)`` the controller (``-K`` for a state feedback, so that
    ``L = K G``).

    Parameters
    ----------
    controller : Controller
        The controller.
    vehicle : QuarterCar, HalfCar or FullCar
        The car it runs on (one design).
    element : Parameters, Device or "ideal"
        The element(s) it commands.
    s : array_like of complex
        Where to evaluate it [rad/s] (``2 pi j f`` on the frequency axis).
    rear : Parameters, Device or "ideal", optional
        A half car's rear element.

    Returns
    -------
    numpy.ndarray of complex
        Shape ``(*s.shape, m, m)`` [N/N]: the loop closes as ``u = -L u``.

    """
    model, M, D = readings(controller, vehicle, element, rear)
    return _ratio(model, M, D, controller)(np.asarray(s, dtype=np.complex128))


def _channel(L: NDArray[np.complex128], i: int) -> NDArray[np.complex128]:
    # l_i = L_ii - L_io (I + L_oo)^-1 L_oi, at every frequency.
    others = [j for j in range(L.shape[-1]) if j != i]
    if not others:
        return L[..., i, i]
    L_oo = L[..., others, :][..., :, others]
    L_io = L[..., i : i + 1, others]
    L_oi = L[..., others, i : i + 1]
    closed = np.eye(len(others)) + L_oo
    return L[..., i, i] - (L_io @ np.linalg.solve(closed, L_oi))[..., 0, 0]


def _refine(value: Callable[[float], float], low: float, high: float) -> float:
    from scipy import optimize  # (SciPy loads when margins are asked for)

    return float(optimize.brentq(value, low, high, xtol=1e-12, rtol=1e-12))


def _gain_margin(
    values: NDArray[np.complex128], omega: Array, one: Callable[[float], complex]
) -> tuple[float, float]:
    # Phase crossovers: Im l changes sign where Re l < 0; the margin nearest 1.
    margin, where = math.inf, math.nan
    for k in np.flatnonzero(np.sign(values.imag[:-1]) != np.sign(values.imag[1:])):
        w = _refine(lambda x: one(x).imag, omega[k], omega[k + 1])
        value = one(w)
        if value.real < 0:  # (a crossing of the positive real axis is no margin)
            candidate = 1.0 / abs(value)
            if abs(math.log(candidate)) < abs(math.log(margin)):
                margin, where = candidate, w / (2.0 * math.pi)
    return margin, where


def _phase_margin(
    values: NDArray[np.complex128], omega: Array, one: Callable[[float], complex]
) -> tuple[float, float]:
    # Gain crossovers: |l| = 1; 180 + arg l wrapped to (-180, 180], the smallest.
    margin, where = math.inf, math.nan
    size = np.abs(values) - 1.0
    for k in np.flatnonzero(np.sign(size[:-1]) != np.sign(size[1:])):
        w = _refine(lambda x: abs(one(x)) - 1.0, omega[k], omega[k + 1])
        pm = 180.0 - (-math.degrees(np.angle(one(w)))) % 360.0
        if abs(pm) < abs(margin):
            margin, where = pm, w / (2.0 * math.pi)
    return margin, where


def _disk_margin(
    values: NDArray[np.complex128], omega: Array, one: Callable[[float], complex]
) -> float:
    # alpha = 1 / max |S - 1/2|, S = 1 / (1 + l): the grid's peak, refined
    # between its neighbours.
    from scipy import optimize

    def size(w: float) -> float:
        return abs(1.0 / (1.0 + one(w)) - 0.5)

    peaks = np.abs(1.0 / (1.0 + values) - 0.5)
    k = int(np.argmax(peaks))
    low, high = omega[max(k - 1, 0)], omega[min(k + 1, omega.size - 1)]
    best = float(peaks[k])
    if high > low:
        found = optimize.minimize_scalar(
            lambda w: -size(w), bounds=(low, high), method="bounded", options={"xatol": 1e-10}
        )
        best = max(best, -float(found.fun))
    return 1.0 / best


def stability_margins(
    controller: Controller,
    vehicle: QuarterCar | HalfCar | FullCar,
    element: Element,
    rear: Element = None,
    f_min: float = 1e-3,
    f_max: float = 1e4,
    points: int = 6000,
) -> Margins:
    """The gain and phase margins of a controller at the actuator input.

    Parameters
    ----------
    controller : Controller
        The controller.
    vehicle : QuarterCar, HalfCar or FullCar
        The car it runs on (one design).
    element, rear : Parameters, Device or "ideal"
        The element(s) it commands, as for
        :func:`~emdamper.control.controller.closed_loop`.
    f_min, f_max : float
        The band searched for crossings [Hz].
    points : int
        Points of the log grid the crossings are bracketed on.

    Returns
    -------
    Margins
        Per command, its margins and where they are taken.

    Raises
    ------
    InputError
        For a band that is not ``0 < f_min < f_max``, too few points, or a
        controller that cannot run on this car.

    """
    if not (0.0 < f_min < f_max < math.inf) or points < 10:
        raise InputError(
            f"f_min = {f_min!r} Hz, f_max = {f_max!r} Hz, points = {points!r} are not "
            "allowed: the band needs 0 < f_min < f_max and at least 10 points"
        )
    model, M, D = readings(controller, vehicle, element, rear)
    assert model.commands is not None
    ratio = _ratio(model, M, D, controller)

    omega = 2.0 * np.pi * np.geomspace(f_min, f_max, points)
    grid = ratio((1j * omega).astype(np.complex128))
    gains, phases, disks = [], [], []
    for i in range(len(model.commands.names)):

        def one(w: float, i: int = i) -> complex:
            return complex(_channel(ratio(np.array([1j * w])), i)[0])

        channel = _channel(grid, i)
        gains.append(_gain_margin(channel, omega, one))
        phases.append(_phase_margin(channel, omega, one))
        disks.append(_disk_margin(channel, omega, one))
    return Margins(
        commands=model.commands.names,
        gain_margin=tuple(g for g, _ in gains),
        phase_margin_deg=tuple(p for p, _ in phases),
        phase_crossover_hz=tuple(f for _, f in gains),
        gain_crossover_hz=tuple(f for _, f in phases),
        disk_margin=tuple(disks),
    )
