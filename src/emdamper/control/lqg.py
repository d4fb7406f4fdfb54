"""Output feedback from real sensors: LQG and the H2 optimum.

A real car does not measure its state. It measures some of
:attr:`~emdamper.control.plant.GeneralizedPlant.sensors`, each with noise:
``y = C_y x + D_yw w + D_yu u + v``, with the road speed ``w`` white of
two-sided intensity ``W`` [(m/s)^2 s] (an ISO 8608 road of waviness 2 at a
speed: ``W = G_v / 2`` for its one-sided velocity PSD ``G_v``) and each
sensor's noise white of one-sided spectral density ``sigma`` [unit/sqrt(Hz)],
two-sided intensity ``V = sigma^2 / 2``.

* ``lqg`` — the Kalman filter of the design model's state from the
  sensors, and the LQR gain (:func:`~emdamper.control.lqr.lqr`) on the
  estimate (the separation principle). The filter's gain is
  ``L = (S C_y' + B_w W D_yw') V_y^-1`` with ``V_y = V + D_yw W D_yw'`` and
  ``S`` the stabilising solution of the filter's Riccati equation. The
  controller is ``x_k' = (A - B_u K - L (C_y - D_yu K)) x_k + L y``,
  ``u = -K x_k``.
* ``h2`` — the controller that minimises the H2 norm of the weighted
  outputs (:func:`~emdamper.control.lqr.weighted_outputs`) from unit-intensity
  road and noise, written from the generalized plant's four blocks by the
  two-Riccati formulas of Doyle, Glover, Khargonekar and Francis (1989). For
  white road and noise it is the LQG controller; its cost is the same norm
  squared, ``J = trace(B_1' X B_1) + trace(R_1 F Y F')``.

Both costs are the stationary ``J`` of the LQR cost under the intensities
designed for. The sensors must see every mode that is not damped: a set
that leaves one unseen is refused with the mode.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from emdamper.control.controller import Controller
from emdamper.control.lqr import check_weights, riccati, weighted_outputs
from emdamper.control.plant import GeneralizedPlant
from emdamper.errors import InputError
from emdamper.vehicle.road import velocity_psd

__all__ = [
    "DEFAULT_NOISE",
    "SENSOR_UNITS",
    "Blocks",
    "blocks",
    "design_loop",
    "h2",
    "loop_cost",
    "lqg",
    "noise_record",
    "road_intensity",
]

Array = NDArray[np.float64]

#: Each sensor's unit (a half car's rear sensors, ``_rear``, and a full
#: car's other corners', ``_front_right`` ..., alike).
SENSOR_UNITS: dict[str, str] = {
    "body_acceleration": "m/s^2",
    "suspension_deflection": "m",
    "relative_speed": "m/s",
    "wheel_acceleration": "m/s^2",
    "machine_speed": "m/s",
}

#: Noise spectral densities of ordinary automotive sensors [unit/sqrt(Hz)],
#: one-sided: a MEMS accelerometer of about 100 ug/sqrt(Hz), a ride-height
#: sensor of 10 um/sqrt(Hz), its rate and a motor encoder's speed through the
#: transmission of about 0.1 mm/s/sqrt(Hz). Illustrative values: give a
#: data sheet's where one is at hand.
DEFAULT_NOISE: dict[str, float] = {
    "body_acceleration": 1e-3,
    "suspension_deflection": 1e-5,
    "relative_speed": 1e-4,
    "wheel_acceleration": 1e-3,
    "machine_speed": 1e-4,
}


def road_intensity(road_class: str | float = "C", speed: float = 20.0) -> float:
    """The two-sided intensity of an ISO 8608 road's speed under a wheel.

    Parameters
    ----------
    road_class : str or float
        An ISO 8608 class letter or ``G_d(n0)`` [m^3] (waviness 2).
    speed : float
        Vehicle speed [m/s], > 0.

    Returns
    -------
    float
        ``W = G_v / 2`` [(m/s)^2 s]: ``E[w(t) w(t + tau)] = W delta(tau)``.

    """
    return float(velocity_psd(1.0, speed, road_class)) / 2.0


def _kind(sensor: str) -> str:
    """A sensor's kind, its corner's suffix taken off (``_rear``, ``_front_right`` ...)."""
    for suffix in ("_front_right", "_rear_left", "_rear_right", "_rear"):
        if sensor.endswith(suffix):
            return sensor.removesuffix(suffix)
    return sensor


def _noise(
    plant: GeneralizedPlant, sensors: tuple[str, ...], noise: Mapping[str, float] | None
) -> Array:
    """The sensors' two-sided noise intensities ``sigma^2 / 2``."""
    noise = dict(noise or {})
    unknown = sorted(set(noise) - set(sensors))
    if unknown:
        raise InputError(
            f"sensor noise of {', '.join(unknown)} is given, but the sensors are "
            f"{', '.join(sensors)}: give noise for the sensors read"
        )
    values = []
    for name in sensors:
        kind = _kind(name)
        sigma = float(noise.get(name, DEFAULT_NOISE.get(kind, math.nan)))
        if not (math.isfinite(sigma) and sigma > 0.0):
            raise InputError(
                f"sensor noise {name} = {noise.get(name)!r} {SENSOR_UNITS.get(kind, '')}/sqrt(Hz)"
                " is not allowed: a noise density must be a finite number > 0 (an ideal "
                "sensor makes the filter singular)"
            )
        values.append(sigma)
    return np.asarray(np.array(values) ** 2 / 2.0, dtype=np.float64)


def _detectable(plant: GeneralizedPlant, C: Array, sensors: tuple[str, ...]) -> None:
    # Hautus: a mode lambda with Re >= 0 is unseen when [lambda I - A; C] loses rank.
    poles, vectors = np.linalg.eig(plant.A)
    for k, p in enumerate(poles):
        if p.real >= -1e-9 * max(1.0, abs(p)):
            seen = np.linalg.norm(C @ vectors[:, k]) > 1e-9 * np.linalg.norm(C)
            if not seen:
                raise InputError(
                    f"sensors {', '.join(sensors)} are not allowed: they do not see the mode "
                    f"at {p.imag / (2 * math.pi):.3g} Hz (growth {p.real:.3g} 1/s), which "
                    "nothing damps; add a sensor that moves with it"
                )


@dataclass(frozen=True)
class Blocks:
    """The generalized plant of output feedback, for unit-intensity road and noise.

    ``x' = A x + B1 w + B2 u``, ``z = C1 x + D12 u``, ``y = C2 x + D21 w + D22 u``
    with ``w`` the road speeds and the sensors' noises, each scaled to unit
    intensity, ``z`` the weighted outputs (:func:`~emdamper.control.lqr.weighted_outputs`),
    ``y`` the sensors.

    Attributes
    ----------
    A, B1, B2, C1, D12, C2, D21, D22 : numpy.ndarray
        The blocks.
    D_yw : numpy.ndarray
        The sensors' direct road term before scaling, ``(p, k)``.
    noise : numpy.ndarray
        The sensors' two-sided noise intensities ``sigma^2 / 2``, ``(p,)``.
    sensors : tuple of str
        The sensors, in the rows of ``y``.
    weights : dict of str to float
        The checked weights.
    intensity : float
        The road speed's two-sided intensity [(m/s)^2 s].

    """

    A: Array
    B1: Array
    B2: Array
    C1: Array
    D12: Array
    C2: Array
    D21: Array
    D22: Array
    D_yw: Array
    noise: Array
    sensors: tuple[str, ...]
    weights: dict[str, float]
    intensity: float


def blocks(
    plant: GeneralizedPlant,
    weights: Mapping[str, float],
    sensors: tuple[str, ...],
    noise: Mapping[str, float] | None = None,
    intensity: float | None = None,
) -> Blocks:
    """The blocks of an output-feedback design on a plant.

    Parameters
    ----------
    plant : GeneralizedPlant
        The design model.
    weights : mapping of str to float
        The cost's weights [SI, on the square of each output]
        (:func:`~emdamper.control.lqr.lqr`).
    sensors : tuple of str
        What the controller reads.
    noise : mapping of str to float, optional
        Per sensor, its noise's one-sided density [unit/sqrt(Hz)].
    intensity : float, optional
        The road speed's two-sided intensity [(m/s)^2 s] (class C at 20 m/s
        by default).

    Returns
    -------
    Blocks
        The scaled blocks.

    Raises
    ------
    InputError
        For bad weights, sensors, noise or intensity, or sensors that do
        not see a mode nothing damps.

    """
    intensity = _intensity(intensity)
    if not (math.isfinite(intensity) and intensity > 0.0):
        raise InputError(
            f"road_intensity = {intensity!r} (m/s)^2 s is not allowed: it must be a finite "
            "number > 0"
        )
    checked = check_weights(weights)
    sensors = tuple(sensors)
    C1, D12 = weighted_outputs(plant, checked)
    C2, D_yw, D22 = plant.measured(sensors)
    _detectable(plant, C2, sensors)
    V = _noise(plant, sensors, noise)
    # The weighted outputs (accelerations, deflections) have no direct road
    # term, so the loop's norms are finite (D11 = 0).
    root = math.sqrt(intensity)
    return Blocks(
        A=plant.A,
        B1=np.hstack([plant.B_w * root, np.zeros((plant.A.shape[0], len(sensors)))]),
        B2=plant.B_u,
        C1=C1,
        D12=D12,
        C2=C2,
        D21=np.hstack([D_yw * root, np.diag(np.sqrt(V))]),
        D22=D22,
        D_yw=D_yw,
        noise=V,
        sensors=sensors,
        weights=checked,
        intensity=intensity,
    )


def design_loop(
    b: Blocks, system: tuple[Array, Array, Array, Array]
) -> tuple[Array, Array, Array, Array]:
    """The design loop from the unit-intensity inputs to the weighted outputs.

    Parameters
    ----------
    b : Blocks
        The plant's blocks.
    system : tuple of numpy.ndarray
        The controller ``(A_k, B_k, C_k, D_k)`` from ``y`` to ``u``.

    Returns
    -------
    tuple of numpy.ndarray
        ``(A, B, C, D)`` over ``[x; x_k]``.

    Raises
    ------
    InputError
        When the controller's direct term closes an algebraic loop.

    """
    A_k, B_k, C_k, D_k = system
    E = np.eye(b.B2.shape[1]) - D_k @ b.D22
    if abs(np.linalg.det(E)) < 1e-12:
        raise InputError("the controller's direct term closes an algebraic loop (I - D_k D22)")
    # u = F_x x + F_k x_k + F_w w, then y = C2 x + D21 w + D22 u.
    F_x, F_k, F_w = (np.linalg.solve(E, X) for X in (D_k @ b.C2, C_k, D_k @ b.D21))
    A = np.block(
        [
            [b.A + b.B2 @ F_x, b.B2 @ F_k],
            [B_k @ (b.C2 + b.D22 @ F_x), A_k + B_k @ b.D22 @ F_k],
        ]
    )
    B = np.vstack([b.B1 + b.B2 @ F_w, B_k @ (b.D21 + b.D22 @ F_w)])
    C = np.hstack([b.C1 + b.D12 @ F_x, b.D12 @ F_k])
    return A, B, C, b.D12 @ F_w


def loop_cost(loop: tuple[Array, Array, Array, Array]) -> tuple[NDArray[np.complex128], float]:
    """The design loop's poles and its H2 norm squared (the stationary cost).

    Parameters
    ----------
    loop : tuple of numpy.ndarray
        ``(A, B, C, D)`` of :func:`design_loop`.

    Returns
    -------
    poles : numpy.ndarray of complex
        [1/s].
    cost : float
        ``trace(C G C')`` with ``A G + G A' + B B' = 0``; infinite for an
        unstable loop or one with a direct term (white noise out).

    """
    from scipy import linalg

    A, B, C, D = loop
    poles = np.linalg.eigvals(A).astype(np.complex128)
    if not np.all(poles.real < 0) or np.any(D != 0):
        return poles, math.inf
    G = linalg.solve_continuous_lyapunov(A, -B @ B.T)
    return poles, float(np.trace(C @ G @ C.T))


def noise_record(b: Blocks) -> dict[str, float]:
    """The noise a design was made for, as a controller records it.

    Parameters
    ----------
    b : Blocks
        The blocks.

    Returns
    -------
    dict of str to float
        Per sensor its one-sided density [unit/sqrt(Hz)], and
        ``road_intensity`` [(m/s)^2 s].

    """
    return {
        **{name: float(math.sqrt(2.0 * v)) for name, v in zip(b.sensors, b.noise, strict=True)},
        "road_intensity": float(b.intensity),
    }


def _design(plant: GeneralizedPlant, method: str, b: Blocks) -> Controller:
    A, B2, C2, D22 = b.A, b.B2, b.C2, b.D22
    R1 = b.D12.T @ b.D12
    X = riccati(A, B2, b.C1.T @ b.C1, R1, b.C1.T @ b.D12, "regulator for these weights")
    F = -np.linalg.solve(R1, B2.T @ X + b.D12.T @ b.C1)  # u = F x on the state
    if method == "lqg":
        # The Kalman filter: process noise B_w W B_w', measurement noise
        # V_y = V + D_yw W D_yw', their correlation B_w W D_yw'.
        W, B_w = b.intensity, plant.B_w
        Vy = np.diag(b.noise) + W * b.D_yw @ b.D_yw.T
        cross = W * B_w @ b.D_yw.T
        Sigma = riccati(A.T, C2.T, W * B_w @ B_w.T, Vy, cross, "Kalman filter")
        L = np.linalg.solve(Vy, C2 @ Sigma + cross.T).T
        K = -F
        A_k = A - B2 @ K - L @ (C2 - D22 @ K)
        B_k, C_k = L, -K
    else:
        # The H2 optimum from the four blocks (D11 = 0, D22 by a loop shift).
        R2 = b.D21 @ b.D21.T
        Y = riccati(A.T, C2.T, b.B1 @ b.B1.T, R2, b.B1 @ b.D21.T, "H2 filter")
        L2 = -np.linalg.solve(R2, C2 @ Y + b.D21 @ b.B1.T).T
        A_k = A + B2 @ F + L2 @ C2 + L2 @ D22 @ F
        B_k, C_k = -L2, F
    system = (
        np.asarray(A_k, dtype=np.float64),
        np.asarray(B_k, dtype=np.float64),
        np.asarray(C_k, dtype=np.float64),
        np.zeros((B2.shape[1], len(b.sensors))),
    )
    poles, cost = loop_cost(design_loop(b, system))
    return Controller(
        method=method,
        design_model=plant.design_model,
        states=plant.states,
        commands=plant.commands,
        gain=np.asarray(-F, dtype=np.float64),
        weights=b.weights,
        closed_loop_poles=poles,
        cost=cost,
        sensors=b.sensors,
        system=system,
        controller_states=tuple(f"estimate_{name}" for name in plant.states),
        noise=noise_record(b),
    )


def lqg(
    plant: GeneralizedPlant,
    weights: Mapping[str, float],
    sensors: tuple[str, ...],
    noise: Mapping[str, float] | None = None,
    road_intensity: float | None = None,
) -> Controller:
    """Design the LQG output feedback: a Kalman filter and the LQR gain.

    Parameters
    ----------
    plant : GeneralizedPlant
        The design model.
    weights : mapping of str to float
        The cost's weights [SI, on the square of each output], as for
        :func:`~emdamper.control.lqr.lqr`.
    sensors : tuple of str
        What the controller reads: keys of the plant's ``sensors``.
    noise : mapping of str to float, optional
        Per sensor, its noise's one-sided spectral density
        [sensor unit/sqrt(Hz)]; :data:`DEFAULT_NOISE` for the others.
    road_intensity : float, optional
        The road speed's two-sided intensity [(m/s)^2 s]; by default an ISO
        8608 class C road at 20 m/s (:func:`road_intensity`).

    Returns
    -------
    Controller
        ``method = "lqg"``: the filter and gain as ``(A_k, B_k, C_k, D_k)``,
        its states the estimates of the design model's, the design loop's
        poles (the regulator's and the filter's) and its stationary cost.

    Raises
    ------
    InputError
        For bad weights, unknown sensors or noise, a noise density that is
        not > 0, a sensor set that leaves an undamped mode unseen, or no
        stabilising solution.

    """
    return _design(plant, "lqg", blocks(plant, weights, sensors, noise, road_intensity))


def h2(
    plant: GeneralizedPlant,
    weights: Mapping[str, float],
    sensors: tuple[str, ...],
    noise: Mapping[str, float] | None = None,
    road_intensity: float | None = None,
) -> Controller:
    """Design the H2-optimal output feedback from the generalized plant's blocks.

    Parameters
    ----------
    plant : GeneralizedPlant
        The design model.
    weights : mapping of str to float
        The cost's weights [SI, on the square of each output], as for
        :func:`~emdamper.control.lqr.lqr`.
    sensors : tuple of str
        What the controller reads: keys of the plant's ``sensors``.
    noise : mapping of str to float, optional
        Per sensor, its noise's one-sided spectral density
        [sensor unit/sqrt(Hz)]; :data:`DEFAULT_NOISE` for the others.
    road_intensity : float, optional
        The road speed's two-sided intensity [(m/s)^2 s]; by default an ISO
        8608 class C road at 20 m/s.

    Returns
    -------
    Controller
        ``method = "h2"``, as :func:`lqg` gives.

    Raises
    ------
    InputError
        As :func:`lqg`.

    """
    return _design(plant, "h2", blocks(plant, weights, sensors, noise, road_intensity))


def _intensity(value: float | None) -> float:
    return road_intensity() if value is None else float(value)
