"""Stationary ride metrics on an ISO 8608 road, computed exactly.

For ``w = 2`` the road speed is white and the state covariance of the closed
loop (:mod:`emdamper.vehicle.loop`) solves the Lyapunov equation
``A P + P A^T + B W B^T = 0`` with ``W = G_v / 2`` (the two-sided intensity
of the one-sided road-speed PSD ``G_v``). A loop fed by the same road at
several delays (a half car's rear wheel meets the front's road ``L/V``
later) adds, for each pair of inputs ``i``, ``j`` with
``tau_j >= tau_i``, the cross term ``e^{A (tau_j - tau_i)} X_ij`` and its
transpose, with ``A X_ij + X_ij A^T + W B_i B_j^T = 0``: still exact. For
any other ``w`` the integrals over the road's band come from
:mod:`emdamper.vehicle.band`: exactly in the loop's modes for a quarter car,
on a dense logarithmic grid for a half car. A closed loop
with an eigenvalue in the right half-plane is reported as unstable, with its
modes, and no stationary metric is computed for it.

A batch of quarter-car designs (a sweep) takes one compiled pass over the designs
(``emdamper.vehicle._kernels.stationary_moments``): each design's Lyapunov
equation, a second one with ``B W B^T = I`` whose positive definite solution
certifies stability (Lyapunov's theorem; unstable designs get NaN), and the
weighted accelerations through the weighting filters' modes rather than
their appended states (``_filter_constants``). The designs run in
parallel on numba's threads. A batch of a car with several road inputs (a
full car's sweep, :mod:`emdamper.vehicle.stack`) is taken design by design.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.display import Displayed, Table
from emdamper.errors import InputError
from emdamper.parameters import Value, validate_positive
from emdamper.simulation.forms import bilinear
from emdamper.vehicle.band import modal_moments, spectral_moments
from emdamper.vehicle.comfort import SEAT_WEIGHTINGS, append_weightings, comfort_band, weighting
from emdamper.vehicle.loop import RideModel
from emdamper.vehicle.moments import completed, mean_powers, plain
from emdamper.vehicle.road import N0, _roughness, _waviness, velocity_psd
from emdamper.vehicle.tracks import on_tracks

__all__ = ["RideMetrics", "ride_metrics"]

#: The outputs every ride model has, reported as RideMetrics fields.
_FIXED = (
    "body_acceleration",
    "suspension_deflection",
    "tyre_deflection",
    "dynamic_tyre_load",
    "absorber_force",
    "actuator_force",
)

# The RMS values that have a field of their own (the rest go to other_rms).
_NAMED = frozenset((*_FIXED, "Wk", "Wd"))

Array = NDArray[np.float64]


#: Unit of every numeric field of :class:`RideMetrics`.
METRIC_UNITS = {
    "body_acceleration_rms": "m/s^2",
    "weighted_body_acceleration_rms": "m/s^2",
    "weighted_body_acceleration_rms_wd": "m/s^2",
    "suspension_deflection_rms": "m",
    "tyre_deflection_rms": "m",
    "dynamic_tyre_load_rms": "N",
    "dynamic_load_ratio": "-",
    "absorber_force_rms": "N",
    "actuator_force_rms": "N",
    "mean_power_dissipated": "W",
    "mean_power_harvestable": "W",
    "mean_power_road": "W",
    "mean_power_machine": "W",
    "mean_power_copper": "W",
    "mean_power_load": "W",
}


@dataclass(frozen=True, repr=False)
class RideMetrics(Displayed):
    """Stationary ride metrics on a random road (NaN when the loop is unstable).

    Each value is a float for one design and an array of the batch's shape
    for a sweep.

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
        ``dynamic_tyre_load_rms`` over the (front) tyre's static load, for a
        quarter car ``(m_s + m_u) g`` [-].
    absorber_force_rms, actuator_force_rms : float
        [N]
    mean_power_road : float
        The power the road puts into the car [W]: the mean of each tyre's
        force on its wheel times the road's speed. Infinite on a white road
        speed with tyre damping (the tyre damper then takes white power).
    mean_power_dissipated : float
        The mechanical losses: passive dampers (and tyre damping) and the
        absorbers' internal friction, leakage and compliance [W].
    mean_power_machine : float
        What the machines take from the suspension, ``-F_a v_eq`` [W];
        negative when the law feeds energy in (power drawn).
    mean_power_copper : float
        The windings' loss [W] (0 without a machine model).
    mean_power_load : float
        What reaches the electrical load [W]: ``R_ext`` of a shunt, the
        supply of a current loop (negative: power drawn from it), or with an
        ideal machine everything it takes. The balance: ``mean_power_road =
        mean_power_dissipated + mean_power_machine`` and
        ``mean_power_machine = mean_power_copper + mean_power_load`` (for a
        machine with ``k_e = k_t``).
    mean_power_harvestable : float
        Deprecated name of ``mean_power_load``, kept for one release.
    stable : bool
    unstable_modes : list of dict
    method : str
        ``"lyapunov"``, ``"modal"`` or ``"spectral"``.
    other_rms : dict of str to float
        RMS of the model's other outputs (a half car's pitch acceleration
        [rad/s^2] and rear-axle values), and the other tyres' dynamic load
        ratios (``dynamic_load_ratio_rear`` [-]).
    other_means : dict of str to float
        The model's other mean powers [W]: a full car's per corner,
        ``mean_power_dissipated_front_left`` ... and
        ``mean_power_harvestable_front_left`` ....

    """

    body_acceleration_rms: Value
    weighted_body_acceleration_rms: Value
    weighted_body_acceleration_rms_wd: Value
    comfort: str | NDArray[np.object_]
    suspension_deflection_rms: Value
    tyre_deflection_rms: Value
    dynamic_tyre_load_rms: Value
    dynamic_load_ratio: Value
    absorber_force_rms: Value
    actuator_force_rms: Value
    mean_power_dissipated: Value
    mean_power_harvestable: Value
    stable: bool | NDArray[np.bool_]
    unstable_modes: list[dict[str, float]] = field(default_factory=list)
    method: str = "lyapunov"
    other_rms: dict[str, Value] = field(default_factory=dict)
    mean_power_road: Value = math.nan
    mean_power_machine: Value = math.nan
    mean_power_copper: Value = math.nan
    mean_power_load: Value = math.nan
    other_means: dict[str, Value] = field(default_factory=dict)

    def _table(self) -> Table:
        rows: list[tuple[str, object, str]] = [
            (name, getattr(self, name), unit) for name, unit in METRIC_UNITS.items()
        ]
        rows += [("comfort (ISO 2631-1)", self.comfort, ""), ("stable", self.stable, "")]
        return Table(f"RideMetrics ({self.method} route)", rows)

    def as_dict(self) -> dict[str, Any]:
        """The metrics by name.

        Returns
        -------
        dict
            Field name -> value, in the units of the attributes.

        """
        return dict(self.__dict__)


def _route(method: str, w: float, one_input: bool, batch: bool) -> str:
    """The route ``method`` names (``auto`` resolved), refused where it cannot go."""
    if method == "auto":
        method = "lyapunov" if w == 2.0 else "modal" if one_input else "spectral"
    if method not in ("lyapunov", "dense", "modal", "spectral"):
        raise InputError(
            f"method = {method!r} is not allowed: lyapunov, dense, modal, spectral or auto"
        )
    if method in ("lyapunov", "dense") and w != 2.0:
        raise InputError("the Lyapunov route needs w = 2 (a white road speed)")
    if batch and method == "dense":
        raise InputError("method = 'dense' takes one design: a batch takes lyapunov")
    if method == "modal" and not one_input:
        raise InputError("the modal route takes a quarter car (one road input), not a half car")
    return method


def ride_metrics(
    model: RideModel,
    road: str | float,
    speed: float,
    w: float = 2.0,
    n_band: tuple[float, float] = (0.011, 2.83),
    method: str = "auto",
    coherence: str = "identical",
) -> RideMetrics:
    """Stationary metrics of ``model`` on an ISO 8608 road at ``speed`` [m/s].

    Parameters
    ----------
    model : RideModel
        The closed loop.
    road : str or float
        Class letter or ``G_d(n0)`` [m^3].
    speed : float
        Vehicle speed [m/s]: it scales the road's temporal spectrum and,
        for a half car, sets the rear wheel's delay.
    w : float
        Waviness [-]; ``w = 2`` makes the road speed white.
    n_band : tuple of float
        Spatial band [cycles/m] of the modal and spectral routes (the Lyapunov route
        covers all frequencies).
    method : {"auto", "lyapunov", "dense", "modal", "spectral"}
        ``lyapunov`` (``w = 2`` only) covers all frequencies; ``modal``
        (exact, one road input: a quarter car) and ``spectral`` (a grid
        of 200 points per decade, any loop) integrate over ``n_band``.
        ``auto`` is ``lyapunov`` for ``w = 2``, otherwise ``modal`` for a
        quarter car and ``spectral`` for a half car. ``dense`` is the
        Lyapunov route by SciPy's dense solver for one design (a half car's
        route; a quarter car's compiled one loads numba, seconds in a new
        process, which a few designs need not wait for).
    coherence : {"identical", "independent", "isotropic"}
        For a car on two tracks (a full car), how its left and right tracks
        relate (:func:`~emdamper.vehicle.road.track_coherence`, at the
        front track's width). Identical tracks take every route (the road's
        warp then never moves); the others only the spectral one, as a
        white road speed on each of two tracks that differ has no finite
        warp.

    Returns
    -------
    RideMetrics
        Floats for one design, arrays for a batch; NaN where a loop is
        unstable.

    Raises
    ------
    InputError
        For a bad road, speed or method, the Lyapunov route with ``w != 2``,
        the modal route with a half or a full car, a coherence that the
        model or the route cannot take.

    """
    G0, w = _roughness(road), _waviness(w)
    speed = float(validate_positive("speed", speed, "m/s"))
    if model.A.ndim > 2 and model.B.shape[-1] > 1:  # a full car's batch: design by design
        return _each(model, lambda m: ride_metrics(m, road, speed, w, n_band, method, coherence))
    model, method, gamma = on_tracks(model, coherence, method, speed, w)
    one_input = model.B.shape[-1] == 1
    batch = model.A.ndim > 2
    method = _route(method, w, one_input, batch)
    white = 4 * math.pi**2 * G0 * N0**2 * float(speed)  # one-sided road-speed PSD [m^2/s^2/Hz]
    intensity, delays = white / 2.0, model.delays(speed)
    stable: Any = True  # pragma: no mutate (every route below sets it)
    # Quarter cars, one or many, take the compiled route, which certifies
    # stability itself; one design's eigenvalues are needed only when it fails.
    compiled = method == "lyapunov" and one_input
    if compiled:
        # (a quarter car needs no delays; a design that reads as unstable here
        # is checked by its eigenvalues below, so bool's mutants only cost time)
        rms, mean, stable = _lyapunov_batch(model, intensity, delays)  # pragma: no mutate
        stable = stable if batch else bool(stable)  # pragma: no mutate
    if not batch and not (compiled and stable):
        unstable = model.unstable_modes()
        if unstable:
            nan = math.nan
            return RideMetrics(
                nan, nan, nan, "", nan, nan, nan, nan, nan, nan, nan, nan, False, unstable, method
            )
        stable = True
        if method in ("lyapunov", "dense"):  # a half car, a marginal quarter car, or asked
            rms, mean = _lyapunov(model, intensity, delays)
    band = (n_band[0] * speed, n_band[1] * speed)
    if method == "modal":
        gain = float(velocity_psd(1.0, speed, G0, w))  # G_v = gain f^(2 - w)
        rms, mean, modal_stable = modal_moments(model, gain, 2.0 - w, band)
        stable = modal_stable if batch else stable  # pragma: no mutate (both True for one design)
    if method == "spectral":
        rms, mean = spectral_moments(
            model, lambda f: velocity_psd(f, speed, G0, w), band, speed, gamma
        )
        if batch:
            stable = model.stable()
    if batch:
        # Designs with an unstable loop have no stationary metrics.
        rms = {k: np.where(stable, v, np.nan) for k, v in rms.items()}
        mean = {k: np.where(stable, v, np.nan) for k, v in mean.items()}
    weighted = {name: rms[name] for name in ("Wk", "Wd")}
    comfort = comfort_band(weighted["Wk"])
    # Each tyre's dynamic load over its own static load.
    ratios = {
        load.replace("dynamic_tyre_load", "dynamic_load_ratio"): rms[load] / static
        for load, static in model.static_loads.items()
    }
    return RideMetrics(
        body_acceleration_rms=rms["body_acceleration"],
        weighted_body_acceleration_rms=weighted["Wk"],
        weighted_body_acceleration_rms_wd=weighted["Wd"],
        comfort=comfort,
        suspension_deflection_rms=rms["suspension_deflection"],
        tyre_deflection_rms=rms["tyre_deflection"],
        dynamic_tyre_load_rms=rms["dynamic_tyre_load"],
        dynamic_load_ratio=ratios.pop("dynamic_load_ratio"),
        absorber_force_rms=rms["absorber_force"],
        actuator_force_rms=rms["actuator_force"],
        mean_power_dissipated=sum(mean[k] for k in model.forms),
        mean_power_harvestable=mean["load"],
        mean_power_road=mean["road"],
        mean_power_machine=mean["harvest"],
        mean_power_copper=mean["copper"],
        mean_power_load=mean["load"],
        stable=stable,
        method=method,
        other_rms={
            **{k: v for k, v in rms.items() if k not in _NAMED},
            **ratios,
        },
        other_means={"mean_power_" + name: mean[name] for name in model.corner_powers},
    )


def _each(model: RideModel, metrics_of: Callable[[RideModel], RideMetrics]) -> RideMetrics:
    """The metrics of each design of a batch, joined into arrays of the batch's shape."""
    shape = model.A.shape[:-2]
    results = [metrics_of(model[index]) for index in np.ndindex(shape)]

    def joined(values: list[Any], dtype: Any = float) -> Any:
        return np.array(values, dtype=dtype).reshape(shape)

    fields: dict[str, Any] = {}
    for item in dataclasses.fields(RideMetrics):
        values = [getattr(r, item.name) for r in results]
        if isinstance(values[0], dict):
            fields[item.name] = {k: joined([v[k] for v in values]) for k in values[0]}
        elif item.name in ("comfort", "stable"):
            fields[item.name] = joined(values, object if item.name == "comfort" else bool)
        elif item.name == "unstable_modes":
            fields[item.name] = []  # a batch reports stability per design
        elif item.name == "method":
            fields[item.name] = values[0]
        else:
            fields[item.name] = joined(values)
    return RideMetrics(**fields)


def _covariance(A: Array, B: Array, intensity: float, delays: tuple[float, ...] = (0.0,)) -> Array:
    """State covariance of ``x' = A x + sum_i B_i w(t - tau_i)`` for one white ``w``.

    Solved after a diagonal balancing ``A~ = T^-1 A T``: the absorber's
    states (a compliance deflection of micrometres, modes at MHz) and the
    vehicle's differ by many decades, which the Bartels-Stewart solver does
    not survive unbalanced. ``P = T P~ T``. Each pair of inputs ``i``, ``j``
    (``tau_j >= tau_i``) adds ``e^{A (tau_j - tau_i)} X_ij`` and its transpose,
    with ``A X_ij + X_ij A^T = -W B_i B_j^T`` (module docstring).
    """
    from scipy.linalg import (  # slow to import: kept out of start-up
        expm,
        matrix_balance,
        solve_continuous_lyapunov,
    )

    # Permuting too would only change the conditioning, not the covariance.
    _, (scale, _) = matrix_balance(A, permute=False, separate=True)  # pragma: no mutate
    At = A / scale[:, None] * scale[None, :]
    Bt = B / scale[:, None]
    order = np.argsort(delays)
    Pt = np.zeros_like(At)
    for a, i in enumerate(order):
        for j in order[a:]:
            X = solve_continuous_lyapunov(At, -intensity * np.outer(Bt[:, i], Bt[:, j]))
            if i == j:
                Pt += X
            else:
                # The front wheel's delay is 0: tau_j - tau_i = tau_j + tau_i for
                # a half car, so the mutation testing cannot tell the signs apart.
                cross = expm(At * (delays[j] - delays[i])) @ X  # pragma: no mutate
                Pt += cross + cross.T
    return np.asarray(Pt * scale[:, None] * scale[None, :])


@functools.cache
def _filter_constants(
    names: tuple[str, ...],
) -> tuple[NDArray[np.complex128], NDArray[np.complex128], Array]:
    """Constants that give each weighted variance from the loop's covariance alone.

    A filter ``z' = A_f z + B_f y``, ``y_w = D_f y + C_f z`` driven by the
    output ``y = c x`` of the loop (covariance ``P``) has
    ``var(y_w) = D_f^2 c P c^T + 2 g^T X c^T``, where ``X = E[z x^T]`` solves
    ``A_f X + X A^T + B_f c P = 0`` and ``g = D_f C_f^T + Q_o B_f`` with the
    filter's observability Gramian ``Q_o`` (``C_f P_z C_f^T`` follows from
    ``X`` by ``tr(Q_o (A_f P_z + P_z A_f^T)) = -C_f P_z C_f^T``). In the
    filter's modes ``mu_r`` (``A_f = V diag(mu) V^-1``, ``beta = V^-1 B_f``)
    ``g^T X c^T = sum_r kappa_r c (mu_r I + A)^-1 P c^T`` with
    ``kappa_r = -(g^T V)_r beta_r``. Conjugate modes give conjugate terms, so
    only the modes with ``Im mu >= 0`` are kept, shared between the
    weightings, their pair's two terms folded into one ``kappa``.

    Returns ``modes`` (r,), ``kappa`` (len(names), r) and ``direct = D_f^2``.
    """
    modes: list[complex] = []
    terms: list[list[tuple[complex, complex]]] = []
    direct = np.zeros(len(names))
    from scipy.linalg import solve_continuous_lyapunov  # slow to import: kept out of start-up

    for w, name in enumerate(names):
        Af, Bf, Cf, Df = weighting(name).state_space()
        mu, V = np.linalg.eig(Af)
        beta = np.linalg.solve(V, Bf[:, 0].astype(complex))
        Qo = solve_continuous_lyapunov(Af.T, -Cf.T @ Cf)
        g = Df[0, 0] * Cf[0] + Qo @ Bf[:, 0]
        direct[w] = Df[0, 0] ** 2
        kept = mu.imag >= 0
        # The conjugate partner's term is the conjugate: fold both into one.
        weight = np.where(np.abs(mu.imag) > 0, 2.0, 1.0)
        terms.append(list(zip(mu[kept], (-(g @ V) * beta * weight)[kept], strict=True)))
        modes.extend(z for z in mu[kept] if not any(abs(z - y) <= 1e-9 * abs(z) for y in modes))
    kappa = np.zeros((len(names), len(modes)), dtype=complex)
    for w, pairs in enumerate(terms):
        for z, k in pairs:
            kappa[w, int(np.argmin(np.abs(np.asarray(modes) - z)))] += k
    return np.asarray(modes), kappa, direct


def _lyapunov_batch(
    model: RideModel, intensity: float, delays: tuple[float, ...]
) -> tuple[dict[str, Any], dict[str, Any], Any]:
    """Exact stationary metrics of a batch of loops, one compiled pass per design.

    Each design's covariance solves its Lyapunov equation (and a second one
    certifies stability); every output, power and weighted acceleration then
    follows from it (``_filter_constants``), without appending the
    filters' states (``emdamper.vehicle._kernels.stationary_moments``).
    """
    from emdamper.vehicle._kernels import chunks, stationary_moments

    A, b, c = model.stationary_inputs
    shape, n = model.A.shape[:-2], model.A.shape[-1]  # pragma: no mutate (A is square)
    count = A.shape[0]
    filters = ("Wk", "Wd")
    modes, kappa, direct = _filter_constants(filters)
    P = np.empty((count, n, n))
    weighted = np.empty((count, len(filters)))
    stable = np.empty(count, dtype=bool)
    stationary_moments(
        A,
        b,
        intensity,
        c,
        modes,
        kappa,
        direct,
        # The designs' split into tasks: any split gives the same numbers.
        chunks(count),  # pragma: no mutate
        P,
        weighted,
        stable,
    )
    if shape:
        P = P.reshape(*shape, n, n)
        rms: dict[str, Any] = {
            name: _rms(bilinear(C, P, C), D) for name, (C, D) in model.outputs.items()
        }
        mean = mean_powers(model, P)
        D_acc = model.outputs["body_acceleration"][1]
        for w, name in enumerate(filters):
            rms[name] = _rms(weighted[:, w].reshape(shape), D_acc)
    else:
        rms, mean = _one_design(model, P, weighted[0].tolist())
    # (a quarter car's one road input needs no delays)
    mean["road"] = _road_power(model, intensity, delays)  # pragma: no mutate
    return rms, mean, stable.reshape(shape)


def _one_design(
    model: RideModel, P: Array, weighted: list[float]
) -> tuple[dict[str, Any], dict[str, Any]]:
    """One design's RMS outputs and mean powers (without the road's) in one product.

    ``weighted`` holds the variances of the body acceleration weighted by
    ``Wk`` and ``Wd``, whose RMS is infinite too when the road reaches the
    body's acceleration directly. The same numbers as a batch's
    term-by-term route (a test compares them), at a few microseconds
    instead of a hundred Python calls.
    """
    names, Q, feedthrough = model.quadratic_metrics
    q = len(feedthrough)
    # (NumPy reads any negative size as the one to infer.)
    values = (Q.reshape(len(names), -1) @ P.reshape(-1)).tolist()  # pragma: no mutate
    variances = [*values[:q], *weighted]
    direct = [*feedthrough, *(feedthrough[names.index("body_acceleration")],) * 2]
    rms = {
        name: math.inf if infinite else max(v, 0.0) ** 0.5  # a rounding below zero reads as 0
        # (zip's strict: the lists have one entry per output by construction)
        for name, v, infinite in zip(
            (*names[:q], "Wk", "Wd"),
            variances,
            direct,
            strict=True,  # pragma: no mutate
        )
    }
    return rms, completed(dict(zip(names[q:], values[q:], strict=True)))  # pragma: no mutate


def _rms(variance: Any, D: Array) -> Any:
    """RMS from a variance; infinite when white noise reaches the output directly."""
    if D.any():  # NaN counts as non-zero, as in D != 0
        return math.inf
    return plain(np.sqrt(np.maximum(0.0, variance)))


def _road_power(model: RideModel, intensity: float, delays: tuple[float, ...]) -> Value:
    """Mean power the road puts in: the sum over wheels of ``E[F_i w_i]``.

    ``F_i`` is wheel ``i``'s tyre force (its dynamic-load output, in the
    order of the road inputs) and ``w_i`` the road speed under it, white of
    two-sided ``intensity`` and met ``delays[i]`` after the first wheel. For
    ``x' = A x + sum_j B_j w(t - tau_j)``,
    ``E[x w_i] = intensity sum_j c_ij e^{A (tau_i - tau_j)} B_j`` with
    ``c_ij = 1/2`` when ``tau_j = tau_i`` and 1 when ``tau_j < tau_i`` (the
    earlier wheels' road has reached the state). A tyre damper (``D != 0``)
    makes it infinite.
    """
    # One road input: a constant of the model (the general loop below gives
    # the same number, so its mutants are equivalent).
    if model.B.shape[-1] == 1:  # pragma: no mutate
        return intensity * model.road_power_gain
    A, B = model.A, model.B
    total: Any = 0.0
    for i, name in enumerate(model.static_loads):
        C, D = model.outputs[name]
        if np.any(np.asarray(D)[..., i] != 0):
            return math.inf
        # (two wheels, the front's delay 0: the mutants of these lines that
        # swap -1 and 1, continue and break, or - and + cannot change a number)
        for j in range(B.shape[-1]):  # pragma: no mutate
            if delays[j] > delays[i]:
                continue  # pragma: no mutate
            if delays[j] == delays[i]:
                reach = 0.5 * B[..., j]
            else:
                from scipy.linalg import expm  # slow to import: only a delayed wheel needs it

                reach = expm(A * (delays[i] - delays[j])) @ B[..., j]  # pragma: no mutate
            # (one design: the product is 1-D, so any axis sums it all)
            total = total + intensity * np.sum(np.asarray(C) * reach, axis=-1)  # pragma: no mutate
    power: Value = plain(total)
    return power


def _lyapunov(
    model: RideModel, intensity: float, delays: tuple[float, ...]
) -> tuple[dict[str, Any], dict[str, Any]]:
    """RMS values and mean powers of one design by a dense solver (SciPy's Bartels-Stewart).

    The route of a half car (a road input per wheel, met with a delay), and
    an independent check of the compiled one.
    """
    # One Lyapunov equation for the loop with both weighting filters appended.
    A, B, weighted = model.weighted(("Wk", "Wd"))
    P_full = _covariance(A, B, intensity, delays)
    n = model.A.shape[-1]  # pragma: no mutate (one design's A is square, 2-D)
    P = P_full[:n, :n]
    rms = {name: _rms(bilinear(C, P, C), D) for name, (C, D) in model.outputs.items()}
    rms.update({name: _rms(bilinear(C, P_full, C), D) for name, (C, D) in weighted.items()})
    for output, (metric, filter_name) in SEAT_WEIGHTINGS.items():
        if output in model.outputs:
            C_seat, D_seat = model.outputs[output]
            A_s, B_s, rows = append_weightings(model.A, model.B, C_seat, D_seat, (filter_name,))
            C_w, D_w = rows[filter_name]
            rms[metric] = _rms(bilinear(C_w, _covariance(A_s, B_s, intensity, delays), C_w), D_w)
    mean = mean_powers(model, P)
    mean["road"] = _road_power(model, intensity, delays)
    return rms, mean
