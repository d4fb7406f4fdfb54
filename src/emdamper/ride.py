"""Ride analysis: the quarter car with a force element and a control law.

The force element between body and wheel (:mod:`emdamper.vehicle`) is one of

* ``None`` — the vehicle's own passive damper only;
* ``"ideal"`` — an ideal actuator that applies the law's force exactly (with
  the viscous law: an ideal viscous damper of the same ``c_a``);
* an absorber's :class:`~emdamper.parameters.Parameters` — the law commands
  the machine force ``F_a``, and the absorber's inertia, compliance and
  leakage shape the force ``F`` that reaches the suspension
  (:mod:`emdamper.plant`; optionally through a machine's current loop or as a
  shunt).

Control laws (the force the law asks for, upward on the body):

* ``viscous`` — ``-c_a v`` with ``v = v_s - v_u`` (closure ``free-end``) or
  ``-c_a v_eq`` (closure ``machine``, absorbers only);
* ``skyhook`` — ``-c_a v_s``;
* ``groundhook`` — ``+c_a v_u`` (the wheel feels ``-c_a v_u``);
* ``hybrid`` — ``-c_a (alpha v_s - (1 - alpha) v_u)``.

Stationary responses to an ISO 8608 road (:mod:`emdamper.road`) are exact:
for ``w = 2`` the road speed is white and the state covariance solves the
Lyapunov equation ``A P + P A^T + B W B^T = 0`` with ``W = G_v / 2`` (the
two-sided intensity of the one-sided road-speed PSD ``G_v``); for any ``w``
the spectral integral ``int |H(j 2 pi f)|^2 G_v(f) df`` over the road's band
is evaluated on a dense logarithmic grid. A closed loop with an eigenvalue
in the right half-plane is reported as unstable, with its modes, and no
stationary metric is computed for it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import matrix_balance, solve_continuous_lyapunov

from emdamper.comfort import comfort_band, weighting
from emdamper.errors import InputError
from emdamper.machine import Machine
from emdamper.network import check_closure, check_gain
from emdamper.parameters import Parameters, validate_value
from emdamper.plant import build_plant
from emdamper.road import N0, _roughness, _waviness, velocity_psd
from emdamper.vehicle import QuarterCar

__all__ = [
    "LAWS",
    "QUANTITIES",
    "Law",
    "RideMetrics",
    "RideModel",
    "build_ride",
    "ride_metrics",
    "transmissibility",
]

Array = NDArray[np.float64]
LAWS = ("viscous", "skyhook", "groundhook", "hybrid")

#: Transmissibility outputs and their units (per unit road displacement, the unit over m).
QUANTITIES = {
    "body_acceleration": "m/s^2",
    "suspension_deflection": "m",
    "tyre_deflection": "m",
    "dynamic_tyre_load": "N",
    "absorber_force": "N",
    "actuator_force": "N",
}

_SD, _VS, _TD, _VU = 0, 1, 2, 3  # vehicle state indices


@dataclass(frozen=True)
class Law:
    """A control law for the force element.

    Parameters
    ----------
    kind : {"viscous", "skyhook", "groundhook", "hybrid"}
    gain : float
        ``c_a`` [N s/m], >= 0.
    closure : {"free-end", "machine"}
        For the viscous law: the speed it feeds back.
    alpha : float
        Hybrid blend in [0, 1]: 1 is skyhook, 0 groundhook.

    """

    kind: str = "viscous"
    gain: float = 0.0
    closure: str = "free-end"
    alpha: float = 0.5

    def __post_init__(self) -> None:
        if self.kind not in LAWS:
            raise InputError(
                f"law = {self.kind!r} is not allowed: law must be one of {', '.join(LAWS)}"
            )
        object.__setattr__(self, "gain", float(check_gain(self.gain)))
        check_closure(self.closure)
        if not 0.0 <= self.alpha <= 1.0:
            raise InputError(f"alpha = {self.alpha!r} is not allowed: alpha must be in [0, 1]")


@dataclass(frozen=True)
class RideModel:
    """The closed loop ``x' = A x + B dz_r/dt`` with its outputs and power forms.

    Attributes
    ----------
    A, B : numpy.ndarray
        ``(..., n, n)`` and ``(n, 1)``; leading axes index designs of a sweep.
    outputs : dict of str to (numpy.ndarray, float)
        Name -> ``(C row, D)``: the output is ``C x + D dz_r/dt``.
    powers : dict of str to numpy.ndarray
        Mean-power forms on ``x`` (``(n, n)``): dissipations are positive.
    harvest : numpy.ndarray or None
        Form of the power the machine takes from the mechanics.
    vehicle : QuarterCar
    label : str

    """

    A: Array
    B: Array
    outputs: dict[str, tuple[Array, float]]
    powers: dict[str, Array]
    harvest: Array | None
    vehicle: QuarterCar
    label: str

    def poles(self) -> NDArray[np.complex128]:
        """Closed-loop eigenvalues [rad/s] (per design for a batch)."""
        return np.asarray(np.linalg.eigvals(self.A), dtype=np.complex128)

    def stable(self) -> Any:
        """Whether every pole is in the open left half-plane (per design)."""
        poles = self.poles()
        scale = np.maximum(1.0, np.max(np.abs(poles), axis=-1))
        return np.all(poles.real < -1e-12 * scale[..., None], axis=-1)

    def unstable_modes(self) -> list[dict[str, float]]:
        """Modes with a non-negative real part: frequency [Hz] and growth rate [1/s].

        A complex pair is one mode (reported once, from its upper pole).
        """
        poles = self.poles()
        scale = max(1.0, float(np.max(np.abs(poles))))
        return [
            {"frequency_hz": float(p.imag) / (2 * math.pi), "growth_rate": float(p.real)}
            for p in poles
            if p.real >= -1e-12 * scale and p.imag >= 0
        ]


def _law_row(law: Law, size: int, v_eq_index: int | None) -> Array:
    row = np.zeros(size)
    c = law.gain
    if law.kind == "viscous":
        if law.closure == "machine":
            if v_eq_index is None:
                raise InputError("the machine-speed closure needs an absorber (it feeds back v_eq)")
            row[v_eq_index] = -c
        else:
            row[_VS], row[_VU] = -c, c
    elif law.kind == "skyhook":
        row[_VS] = -c
    elif law.kind == "groundhook":
        row[_VU] = c
    else:
        row[_VS], row[_VU] = -c * law.alpha, c * (1 - law.alpha)
    return row


def build_ride(
    vehicle: QuarterCar,
    element: Parameters | str | None,
    law: Law | None = None,
    machine: Machine | None = None,
    mode: str = "ideal",
    R_ext: float | None = None,
    label: str = "",
) -> RideModel:
    """Assemble the quarter car with its force element and law (module docstring)."""
    law = law if law is not None else Law()
    if isinstance(element, str) and element != "ideal":
        raise InputError(f"element {element!r} is not allowed: use None, 'ideal' or Parameters")
    plant = None
    shape: tuple[int, ...] = ()
    if isinstance(element, Parameters):
        # A family of devices gives a batch of loops (leading axes), for sweeps.
        shape = element.shape
        plant = build_plant(element, 0.0, "free-end", machine, mode, fold_law=False, R_ext=R_ext)
    na = plant.n_states if plant is not None else 0
    n = 4 + na
    law_row = _law_row(law, n, 4 + 1 if plant is not None else None)
    v_row = np.zeros(n)
    v_row[_VS], v_row[_VU] = 1.0, -1.0
    # The element's force on the body, as a row over x, and its dynamics.
    A = np.zeros((*shape, n, n))
    if plant is None:
        force = np.zeros(n) if element is None else law_row
        actuator = force
        forms_element: dict[str, Array] = {}
        harvest = (
            None if element is None else _outer(force, v_row)
        )  # -F v taken by an ideal actuator
        if harvest is not None:
            harvest = -harvest
    else:
        # w_a = [x_a; v; F_in; F_f] = T x
        T = np.zeros((na + 3, n))
        T[:na, 4:] = np.eye(na)
        T[na] = v_row
        if mode != "shunt":
            T[na + 1] = law_row
        A[..., 4:, :] = np.concatenate([plant.A, plant.B], axis=-1) @ T
        C_F, D_F = plant.output("F")
        force = np.concatenate([C_F, D_F], axis=-1) @ T
        C_A, D_A = plant.output("F_a")
        actuator = np.concatenate([C_A, D_A], axis=-1) @ T
        forms_element = {
            name: T.T @ Q @ T for name, Q in plant.powers.items() if plant.balance.get(name, 0) < 0
        }
        # The machine takes -F_a v_eq from the mechanics (harvested, if shunted).
        harvest = (
            T.T @ plant.powers["harvested"] @ T
            if mode == "shunt"
            else -(T.T @ plant.powers["machine"] @ T)
        )
    q = vehicle
    A[..., _SD, :] = v_row
    A[..., _VS, :] = (-q.k_s * _unit(n, _SD) - q.c_s * v_row + force) / q.m_s
    A[..., _TD, _VU] = 1.0
    A[..., _VU, :] = (
        q.k_s * _unit(n, _SD)
        + q.c_s * v_row
        - force
        - q.k_t * _unit(n, _TD)
        - q.c_tyre * _unit(n, _VU)
    ) / q.m_u
    B = np.zeros((n, 1))
    B[_TD, 0] = -1.0
    B[_VU, 0] = q.c_tyre / q.m_u
    outputs = {
        "body_acceleration": (A[..., _VS, :].copy(), float(B[_VS, 0])),
        "suspension_deflection": (_unit(n, _SD), 0.0),
        "tyre_deflection": (_unit(n, _TD), 0.0),
        # More load on the road is positive: -(k_t (z_u - z_r) + c_tyre (dz_u - dz_r)).
        "dynamic_tyre_load": (-(q.k_t * _unit(n, _TD) + q.c_tyre * _unit(n, _VU)), q.c_tyre),
        "absorber_force": (force, 0.0),
        "actuator_force": (actuator, 0.0),
    }
    powers = {"passive_damper": q.c_s * _outer(v_row, v_row), **forms_element}
    return RideModel(
        A=A, B=B, outputs=outputs, powers=powers, harvest=harvest, vehicle=vehicle, label=label
    )


def _unit(n: int, index: int) -> Array:
    row = np.zeros(n)
    row[index] = 1.0
    return row


def _outer(a: Array, b: Array) -> Array:
    product = np.outer(a, b)
    return 0.5 * (product + product.T)


def transmissibility(
    model: RideModel, quantity: str, frequency_hz: ArrayLike
) -> NDArray[np.complex128]:
    """Response of ``quantity`` per unit road displacement [unit/m] at ``frequency_hz``.

    ``H(s) = s (C (sI - A)^-1 B + D)``: the road displacement's derivative is
    the model's input.
    """
    if quantity not in QUANTITIES:
        allowed = ", ".join(QUANTITIES)
        raise InputError(
            f"quantity = {quantity!r} is not allowed: quantity must be one of {allowed}"
        )
    C, D = model.outputs[quantity]
    s = 2j * np.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    n = model.A.shape[0]
    x = np.linalg.solve(
        s[:, None, None] * np.eye(n) - model.A, np.broadcast_to(model.B, (s.size, n, 1))
    )
    return np.asarray(s * (x[..., 0] @ C + D), dtype=np.complex128)


@dataclass(frozen=True)
class RideMetrics:
    """Stationary ride metrics on a random road (NaN when the loop is unstable).

    Attributes
    ----------
    body_acceleration_rms : float
        [m/s^2]
    weighted_body_acceleration_rms : float
        ISO 2631-1 ``Wk``-weighted [m/s^2].
    weighted_body_acceleration_rms_wd : float
        ``Wd``-weighted [m/s^2] (the horizontal weighting, for comparison).
    comfort : str
        ISO 2631-1 reaction for the ``Wk`` value.
    suspension_deflection_rms, tyre_deflection_rms : float
        [m]
    dynamic_tyre_load_rms : float
        [N]
    dynamic_load_ratio : float
        ``dynamic_tyre_load_rms`` over the static load ``(m_s + m_u) g`` [-].
    absorber_force_rms, actuator_force_rms : float
        [N]
    mean_power_dissipated : float
        All dissipation in the suspension: passive damper and absorber [W].
    mean_power_harvestable : float
        Mean power the machine takes from the mechanics [W].
    stable : bool
    unstable_modes : list of dict
    method : str
        ``"lyapunov"`` or ``"spectral"``.

    """

    body_acceleration_rms: float
    weighted_body_acceleration_rms: float
    weighted_body_acceleration_rms_wd: float
    comfort: str
    suspension_deflection_rms: float
    tyre_deflection_rms: float
    dynamic_tyre_load_rms: float
    dynamic_load_ratio: float
    absorber_force_rms: float
    actuator_force_rms: float
    mean_power_dissipated: float
    mean_power_harvestable: float
    stable: bool
    unstable_modes: list[dict[str, float]] = field(default_factory=list)
    method: str = "lyapunov"

    def as_dict(self) -> dict[str, Any]:
        """The metrics by name."""
        return dict(self.__dict__)


def _weighted(
    model: RideModel, names: tuple[str, ...]
) -> tuple[Array, Array, dict[str, tuple[Array, float]]]:
    """The loop with weighting filters driven by the body acceleration appended.

    Returns ``A``, ``B`` of the augmented system and, per weighting, the
    ``(C row, D)`` of its weighted acceleration.
    """
    C_acc, D_acc = model.outputs["body_acceleration"]
    n = model.A.shape[-1]
    batch = model.A.shape[:-2]
    filters = [weighting(name).state_space() for name in names]
    size = n + sum(f[0].shape[0] for f in filters)
    A = np.zeros((*batch, size, size))
    A[..., :n, :n] = model.A
    B = np.zeros((size, 1))
    B[:n] = model.B
    rows: dict[str, tuple[Array, float]] = {}
    start = n
    for name, (Af, Bf, Cf, Df) in zip(names, filters, strict=True):
        stop = start + Af.shape[0]
        A[..., start:stop, :n] = Bf @ C_acc[..., None, :]
        A[..., start:stop, start:stop] = Af
        B[start:stop] = Bf * D_acc
        C = np.zeros((*batch, size))
        C[..., :n] = Df[0, 0] * C_acc
        C[..., start:stop] = Cf[0]
        rows[name] = (C, float(Df[0, 0] * D_acc))
        start = stop
    return A, B, rows


def ride_metrics(
    model: RideModel,
    road: str | float,
    speed: float,
    w: float = 2.0,
    n_band: tuple[float, float] = (0.011, 2.83),
    method: str = "auto",
) -> RideMetrics:
    """Stationary metrics of ``model`` on an ISO 8608 road at ``speed`` [m/s].

    Parameters
    ----------
    model : RideModel
        The closed loop.
    road : str or float
        Class letter or ``G_d(n0)`` [m^3].
    speed : float
        [m/s]
    w : float
        Waviness; ``w = 2`` makes the road speed white.
    n_band : tuple of float
        Spatial band [cycles/m] of the spectral route (the Lyapunov route
        covers all frequencies).
    method : {"auto", "lyapunov", "spectral"}
        ``auto`` is Lyapunov for ``w = 2``, spectral otherwise.

    """
    G0, w = _roughness(road), _waviness(w)
    speed = float(validate_value("speed", speed, "m/s", "finite and > 0", 0.0, False))
    if method == "auto":
        method = "lyapunov" if w == 2.0 else "spectral"
    if method not in ("lyapunov", "spectral"):
        raise InputError(f"method = {method!r} is not allowed: lyapunov, spectral or auto")
    if method == "lyapunov" and w != 2.0:
        raise InputError("the Lyapunov route needs w = 2 (a white road speed)")
    q = model.vehicle
    batch = model.A.ndim > 2
    if batch and method != "lyapunov":
        raise InputError("a batch of designs takes the Lyapunov route (w = 2)")
    unstable = [] if batch else model.unstable_modes()
    if unstable:
        nan = math.nan
        return RideMetrics(
            nan, nan, nan, "", nan, nan, nan, nan, nan, nan, nan, nan, False, unstable, method
        )
    white = 4 * math.pi**2 * G0 * N0**2 * float(speed)  # one-sided road-speed PSD [m^2/s^2/Hz]
    if method == "lyapunov":
        rms, mean = _lyapunov(model, white / 2.0)
    else:
        rms, mean = _spectral(
            model, lambda f: velocity_psd(f, speed, G0, w), (n_band[0] * speed, n_band[1] * speed)
        )
    weighted = {name: rms[name] for name in ("Wk", "Wd")}
    stable: Any = True
    if batch:
        # Designs with an unstable loop have no stationary metrics.
        stable = model.stable()
        rms = {k: np.where(stable, v, np.nan) for k, v in rms.items()}
        mean = {k: np.where(stable, v, np.nan) for k, v in mean.items()}
        weighted = {name: rms[name] for name in ("Wk", "Wd")}
    comfort: Any = (
        np.vectorize(comfort_band, otypes=[object])(weighted["Wk"])
        if batch
        else comfort_band(weighted["Wk"])
    )
    return RideMetrics(
        body_acceleration_rms=rms["body_acceleration"],
        weighted_body_acceleration_rms=weighted["Wk"],
        weighted_body_acceleration_rms_wd=weighted["Wd"],
        comfort=comfort,
        suspension_deflection_rms=rms["suspension_deflection"],
        tyre_deflection_rms=rms["tyre_deflection"],
        dynamic_tyre_load_rms=rms["dynamic_tyre_load"],
        dynamic_load_ratio=rms["dynamic_tyre_load"] / q.static_tyre_load,
        absorber_force_rms=rms["absorber_force"],
        actuator_force_rms=rms["actuator_force"],
        mean_power_dissipated=sum(mean[k] for k in model.powers),
        mean_power_harvestable=mean.get("harvest", 0.0),
        stable=stable,
        method=method,
    )


def _covariance(A: Array, B: Array, intensity: float) -> Array:
    """State covariance of ``x' = A x + B w`` for white ``w`` of the given intensity.

    Solved after a diagonal balancing ``A~ = T^-1 A T``: the absorber's
    states (a compliance deflection of micrometres, modes at MHz) and the
    vehicle's differ by many decades, which the Bartels-Stewart solver does
    not survive unbalanced. ``P = T P~ T``.
    """
    _, (scale, _) = matrix_balance(A, permute=False, separate=True)
    At = A / scale[:, None] * scale[None, :]
    Bt = B / scale[:, None]
    Pt = solve_continuous_lyapunov(At, -intensity * Bt @ Bt.T)
    return np.asarray(Pt * scale[:, None] * scale[None, :])


def _balance(A: Array, sweeps: int = 6) -> Array:
    """Osborne's diagonal balancing of a batch: ``d`` giving ``D^-1 A D`` equal row/column norms."""
    n = A.shape[-1]
    scale = np.ones(A.shape[:-1])
    off = ~np.eye(n, dtype=bool)
    for _ in range(sweeps):
        At = np.where(off, A / scale[..., :, None] * scale[..., None, :], 0.0)
        columns = np.sqrt(np.sum(At**2, axis=-2))
        rows = np.sqrt(np.sum(At**2, axis=-1))
        usable = (columns > 0) & (rows > 0)
        # Column i grows with d_i and row i shrinks with it: equalise them.
        scale = scale * np.where(usable, np.sqrt(rows / np.where(usable, columns, 1.0)), 1.0)
    return scale


def _lyapunov_batch(model: RideModel, intensity: float) -> tuple[dict[str, Any], dict[str, Any]]:
    """Exact stationary metrics of a batch of loops, in modal coordinates.

    With ``A = V diag(lambda) V^-1`` (after balancing) and modal inputs
    ``g = V^-1 B``, a white input of intensity ``W`` gives the modal
    covariance ``-W g_i conj(g_j) / (lambda_i + conj(lambda_j))``. The
    weighting filters are driven by the loop and never act back, so the
    augmented system is block triangular: its modes are the loop's (with
    eigenvectors extended by ``(lambda I - A_f)^-1 B_f C_acc v``) and the
    filter's own. Every variance is then a sum over pairs of modes, with a
    6x6 eigendecomposition per design instead of a 20x20 one.
    """
    scale = _balance(model.A)
    A = model.A / scale[..., :, None] * scale[..., None, :]
    values, V = np.linalg.eig(A)
    g = np.linalg.solve(V, (model.B[:, 0] / scale).astype(complex)[..., None])[..., 0]
    pair = values[..., :, None] + np.conj(values[..., None, :])
    modal = -intensity * g[..., :, None] * np.conj(g[..., None, :]) / pair
    P = (
        np.real(V @ modal @ np.conj(np.swapaxes(V, -1, -2)))
        * scale[..., :, None]
        * scale[..., None, :]
    )

    def variance(a: Array, total_pair: Array) -> Array:
        # -W sum_ij a_i conj(a_j) / (Lambda_i + conj(Lambda_j)), real part.
        terms = a[..., :, None] * np.conj(a[..., None, :]) / total_pair
        return np.asarray(np.maximum(0.0, -intensity * np.real(np.sum(terms, axis=(-2, -1)))))

    rms: dict[str, Any] = {}
    for name, (C, D) in model.outputs.items():
        rms[name] = (
            math.inf
            if D != 0
            else np.sqrt(np.maximum(0.0, np.einsum("...i,...ij,...j->...", C, P, C)))
        )
    C_acc, D_acc = model.outputs["body_acceleration"]
    c_loop = (
        (C_acc * scale) @ V
        if np.ndim(C_acc) == 1
        else np.einsum("...i,...ij->...j", C_acc * scale, V)
    )
    for name in ("Wk", "Wd"):
        Af, Bf, Cf, Df = weighting(name).state_space()
        mu, Vf = np.linalg.eig(Af)
        bf = np.linalg.solve(Vf, Bf[:, 0].astype(complex))
        # Filter part of each loop mode's eigenvector, in the filter's modes:
        # (lambda - mu)^-1 bf * (C_acc v), then the input's filter components.
        response = bf / (values[..., :, None] - mu)  # (..., n, m)
        x_modal = response * c_loop[..., :, None]
        g_filter = -np.einsum("...im,...i->...m", x_modal, g)
        a = np.concatenate(
            [
                (Df[0, 0] * c_loop + np.einsum("m,...im->...i", Cf[0] @ Vf, x_modal)) * g,
                (Cf[0] @ Vf) * g_filter,
            ],
            axis=-1,
        )
        everything = np.concatenate(
            [values, np.broadcast_to(mu, (*values.shape[:-1], mu.size))], axis=-1
        )
        total_pair = everything[..., :, None] + np.conj(everything[..., None, :])
        rms[name] = np.sqrt(variance(a, total_pair)) if D_acc == 0 else math.inf
    mean = {
        k: np.einsum("...ij,...ji->...", np.broadcast_to(Q, P.shape), P)
        for k, Q in model.powers.items()
    }
    if model.harvest is not None:
        mean["harvest"] = np.einsum("...ij,...ji->...", model.harvest, P)
    return rms, mean


def _lyapunov(model: RideModel, intensity: float) -> tuple[dict[str, Any], dict[str, Any]]:
    if model.A.ndim > 2:
        return _lyapunov_batch(model, intensity)
    # One Lyapunov equation for the loop with both weighting filters appended.
    A, B, weighted = _weighted(model, ("Wk", "Wd"))
    P_full = _covariance(A, B, intensity)
    n = model.A.shape[-1]
    P = P_full[..., :n, :n]

    def rms_of(C: Array, D: float, covariance: Array) -> Any:
        if D != 0:
            return math.inf
        variance = np.einsum("...i,...ij,...j->...", C, covariance, C)
        return _plain(np.sqrt(np.maximum(0.0, variance)))

    def mean_of(Q: Array) -> Any:
        return _plain(np.einsum("...ij,...ji->...", np.broadcast_to(Q, P.shape), P))

    rms = {name: rms_of(C, D, P) for name, (C, D) in model.outputs.items()}
    rms.update({name: rms_of(C, D, P_full) for name, (C, D) in weighted.items()})
    mean = {name: mean_of(Q) for name, Q in model.powers.items()}
    if model.harvest is not None:
        mean["harvest"] = mean_of(model.harvest)
    return rms, mean


def _plain(value: Any) -> Any:
    array = np.asarray(value, dtype=float)
    return float(array) if array.ndim == 0 else array


def _spectral(
    model: RideModel, psd: Any, band: tuple[float, float]
) -> tuple[dict[str, float], dict[str, float]]:
    # int g(f) df = int g(f) f d(ln f) on a log grid fine enough to resolve
    # resonances with damping ratios down to ~1e-3 (200 points per decade).
    f = np.logspace(
        math.log10(band[0]), math.log10(band[1]), int(200 * math.log10(band[1] / band[0])) + 2
    )
    s = 2j * np.pi * f
    n = model.A.shape[0]
    x = np.linalg.solve(
        s[:, None, None] * np.eye(n) - model.A, np.broadcast_to(model.B, (f.size, n, 1))
    )[..., 0]
    G = psd(f)

    def integral(values: Array) -> float:
        return float(np.trapezoid(values * G * f, np.log(f)))

    rms = {
        name: math.sqrt(integral(np.abs(x @ C + D) ** 2)) for name, (C, D) in model.outputs.items()
    }
    acc = x @ model.outputs["body_acceleration"][0] + model.outputs["body_acceleration"][1]
    for name in ("Wk", "Wd"):
        rms[name] = math.sqrt(integral(np.abs(acc * weighting(name)(f)) ** 2))
    # Mean of x^T Q x for a real symmetric Q: int Re(x^H Q x) G df.
    mean = {
        name: integral(np.real(np.einsum("fi,ij,fj->f", np.conj(x), Q, x)))
        for name, Q in model.powers.items()
    }
    if model.harvest is not None:
        mean["harvest"] = integral(np.real(np.einsum("fi,ij,fj->f", np.conj(x), model.harvest, x)))
    return rms, mean
