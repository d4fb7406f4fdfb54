"""The electrical constants from test-rig records with measured current or voltage.

A second stage after the mechanical fit: the five lumped parameters are
known (from :func:`~emdamper.identification.time_fit.fit_time` or
:func:`~emdamper.identification.frequency_fit.fit_frequency` on ``F_a = 0`` tests), and
records of the machine at work add its current ``i`` [A] and, for a driven
machine, its terminal voltage ``u`` [V] (:mod:`emdamper.machine` for the
model). Every equation is linear in the unknowns, so each is an ordinary
least-squares problem, solved jointly over the records.

What the data determine
-----------------------
* **Force constant** ``K_f = k_t / tau_m`` [N/A], from the force: the
  measured force is the device's response to the motion and to
  ``F_a = K_f i`` (``-K_f i`` for a shunted machine, whose current the EMF
  drives), plus the free response of each record's unknown initial state
  (two more unknowns per record).
* **Driven machine** (``mode="current"``, with voltage):
  ``u = R i + L di/dt + K_e v_eq`` gives ``R`` [ohm], ``L`` [H] and the EMF
  constant ``K_e = k_e / tau_m`` [V s/m], with ``v_eq`` [m/s] simulated
  from the motion, the fitted force and the initial state.
* **Shunted machine** (``mode="shunt"``, terminals on a known ``R_ext``):
  ``K_e v_eq = (R + R_ext) i + L di/dt`` has no absolute scale, because
  nothing measures the EMF on its own: only the ratios
  ``(R + R_ext) / K_e`` [ohm m/(V s)] and ``L / K_e`` [H m/(V s)] are
  identifiable, and with them the shunt's damping
  ``c_sh(0) = K_f K_e / (R + R_ext)`` [N s/m]. Only with the assumption
  ``k_e = k_t`` (a lossless conversion in SI units, ``assume_equal=True``)
  do ``K_e``, ``R`` and ``L`` follow.
* **Rotary constants**: ``k_t`` [N m/A] and ``k_e`` [V s/rad] only when the
  transmission's ``tau_m`` [m/rad] is given; the data see the machine
  through it.

The derivative ``di/dt`` of a sampled, noisy current would amplify its
noise and bias ``L`` low (an error in a regressor). So the electrical
equation is fitted after one zero-phase low-pass filter (4th-order
Butterworth, forward and backward) applied alike to every signal in it,
which leaves a linear equation exact (a state-variable filter, as in
continuous-time system identification); the corner is twice the frequency
below which 99.9 % of the current's power lies, at most 0.4 of the Nyquist
frequency, and the filter's settling at each end is dropped. Uncertainties
are conditional on the mechanical parameters and allow for coloured
residuals (a covariance estimated in the frequency domain, see
``_least_squares``); the same flags as the mechanical fit (a flat
direction, an interval wider than a factor 3 either way) and a value that
is not positive mark a constant as not identifiable.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.identification.fitting import spectral_sandwich
from emdamper.parameters import Parameters, validate_non_negative, validate_positive
from emdamper.simulation.absorber import simulate
from emdamper.simulation.signals import Record

__all__ = ["CONSTANTS", "ElectricalFit", "fit_electrical"]

Array = NDArray[np.float64]

#: Unit and meaning of every constant that may be reported.
CONSTANTS: dict[str, tuple[str, str]] = {
    "K_f": ("N/A", "force constant k_t / tau_m"),
    "K_e": ("V s/m", "EMF constant k_e / tau_m"),
    "R": ("ohm", "winding resistance"),
    "L": ("H", "winding inductance"),
    "R_total/K_e": ("ohm m/(V s)", "(R + R_ext) / K_e"),
    "L/K_e": ("H m/(V s)", "L / K_e"),
    "c_sh": ("N s/m", "shunt damping at low frequency K_f K_e / (R + R_ext)"),
    "k_t": ("N m/A", "torque constant K_f tau_m"),
    "k_e": ("V s/rad", "back-EMF constant K_e tau_m"),
}


@dataclass(frozen=True)
class ElectricalFit:
    """The electrical constants (or their combinations) the records determine.

    Attributes
    ----------
    mode : {"current", "shunt"}
        How the machine was run.
    values : dict of str to float
        Each identified constant in its unit (:data:`CONSTANTS`).
    standard_errors : dict of str to float
        Same units.
    confidence_95 : dict of str to (float, float)
        95 % intervals.
    identifiable : dict of str to bool
        Whether the data determine each constant.
    reasons : dict of str to str
        Why a constant is not identifiable, or which assumption it rests on.
    residual_rms : dict of str to float
        RMS residual of each equation relative to the RMS of its target
        [-]: ``"force"``, and ``"voltage"`` or ``"current"``.

    """

    mode: str
    values: dict[str, float]
    standard_errors: dict[str, float]
    confidence_95: dict[str, tuple[float, float]]
    identifiable: dict[str, bool]
    reasons: dict[str, str]
    residual_rms: dict[str, float]

    def units(self) -> dict[str, str]:
        """The unit of each reported constant.

        Returns
        -------
        dict of str to str
            Constant -> unit (:data:`CONSTANTS`).

        """
        return {name: CONSTANTS[name][0] for name in self.values}


@dataclass
class _Linear:
    """An ordinary least-squares estimate with its covariance."""

    names: tuple[str, ...]
    values: Array
    covariance: Array
    doubts: list[str]  # per unknown: why the data may not determine it, "" if they do
    residual_rms: float
    dof: int

    def estimate(self, j: int) -> tuple[float, float, str]:
        """Unknown ``j``'s value, standard error and doubt (``""`` when none)."""
        return float(self.values[j]), math.sqrt(max(self.covariance[j, j], 0.0)), self.doubts[j]


def _least_squares(X: Array, y: Array, names: tuple[str, ...]) -> _Linear:
    """Least squares with a covariance that allows coloured residuals.

    The residuals of these equations are far from white: the device filters
    the noise of the measured motion and current (the force equation), and
    the state-variable filter smooths the electrical one. Their correlation
    is small at every lag but long, and the regressors are band-limited, so
    a lag-window (Newey-West) estimate with a short window misses most of
    it: at 1 % noise on every channel the spread of ``K_f`` was 2.5 times
    such a standard error. So the covariance is ``(X'X)^-1 S (X'X)^-1`` with
    ``S = Var(X'e)`` from the frequency domain
    (:func:`~emdamper.identification.fitting.spectral_sandwich`).
    """
    # Columns scaled to unit norm: the unknowns span many decades.
    norms = np.linalg.norm(X, axis=0)
    norms = np.where(norms > 0, norms, 1.0)
    Xs = X / norms
    U, singular, Vt = np.linalg.svd(Xs, full_matrices=False)
    tolerance = 1e-9 * (singular[0] if singular.size else 1.0)
    inverse = np.where(singular > tolerance, 1.0 / np.where(singular > tolerance, singular, 1.0), 0)
    scaled = (Vt.T * inverse) @ (U.T @ y)
    residual = y - Xs @ scaled
    dof = max(1, y.size - int(np.sum(singular > tolerance)))
    S = spectral_sandwich(Xs, residual) * y.size / dof
    bread = (Vt.T * inverse**2) @ Vt
    cov = bread @ S @ bread / np.outer(norms, norms)
    flat = np.zeros(len(norms), dtype=bool)
    for k in np.flatnonzero(singular <= tolerance):
        flat |= np.abs(Vt[k]) > 0.1
    # A term far below the residual cannot be told from noise, whatever its
    # interval says: a regressor that is itself mostly noise (di/dt of a
    # constant current) is fitted with a value near 0 and a small error.
    faint = np.sqrt(np.mean((Xs * scaled) ** 2, axis=0)) < 0.1 * np.sqrt(np.mean(residual**2))
    doubts = [
        "lies in a flat direction of the fit"
        if flat[j]
        else "its term is below a tenth of the residual: the data cannot tell it from noise"
        if faint[j]
        else ""
        for j in range(len(norms))
    ]
    rms = float(np.sqrt(np.mean(residual**2)) / max(np.sqrt(np.mean(y**2)), 1e-300))
    return _Linear(names, scaled / norms, cov, doubts, rms, dof)


class _Record:
    """A record's arrays, checked for what the electrical fit needs."""

    def __init__(self, record: Record, number: int, voltage: bool):
        if not isinstance(record, Record):
            raise InputError(f"record {number}: expected a Record, got {type(record).__name__}")
        needed = {"force": "N", "current": "A"} | ({"voltage": "V"} if voltage else {})
        missing = [
            f"{name} [{unit}]" for name, unit in needed.items() if getattr(record, name) is None
        ]
        if missing:
            raise InputError(
                f"record {number}: the electrical fit needs the column(s) {', '.join(missing)}"
            )
        self.time = record.time
        self.record = record
        self.force = np.asarray(record.force)
        self.current = np.asarray(record.current)
        self.voltage = record.voltage

    def runs(self, params: Parameters, sign: float) -> Array:
        """Force and ``v_eq`` of four runs, shape ``(4, 2, samples)``.

        Runs: the motion alone; ``F_a = sign * i`` alone; the free responses
        to a unit ``delta`` [m] and a unit ``v_eq`` [m/s].
        """
        zeros = np.zeros((3, self.time.size))
        motion = (
            self.record.velocity if self.record.velocity is not None else self.record.displacement
        )
        rows = np.concatenate([np.asarray(motion, dtype=float)[None, :], zeros])
        force = np.zeros((4, self.time.size))
        force[1] = sign * self.current
        run = simulate(
            params,
            self.time,
            velocity=rows if self.record.velocity is not None else None,
            displacement=rows if self.record.velocity is None else None,
            actuator_force=force,
            initial_state=np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]),
            energy=False,
            outputs=["F", "v_eq"],
        )
        return np.stack([run.signals["F"], run.signals["v_eq"]], axis=1)


def _state_variable_filter(
    time: Array, current: Array, signals: Sequence[Array | None]
) -> list[Array]:
    """The filtered current, its derivative and the other signals (module docstring)."""
    dt = float(time[1] - time[0])
    nyquist = 0.5 / dt
    power = np.abs(np.fft.rfft(current - current.mean())) ** 2
    f = np.fft.rfftfreq(current.size, dt)
    share = np.cumsum(power) / max(float(power.sum()), 1e-300)
    corner = min(2.0 * float(f[min(int(np.searchsorted(share, 0.999)), f.size - 1)]), 0.4 * nyquist)
    corner = max(corner, 4.0 * float(f[1]))
    from scipy import signal  # slow to import: kept out of start-up

    sos = signal.butter(4, corner / nyquist, output="sos")
    out = [signal.sosfiltfilt(sos, np.asarray(x, dtype=float)) for x in signals if x is not None]
    rate = np.gradient(out[0], time)
    # Drop the filter's settling, a few of its time constants, at both ends.
    edge = min(int(3.0 / (corner * dt)), time.size // 10)
    keep = slice(edge, time.size - edge)
    return [out[0][keep], rate[keep], *(x[keep] for x in out[1:])]


def fit_electrical(
    records: Record | Sequence[Record],
    params: Parameters,
    mode: str = "current",
    R_ext: float | None = None,
    tau_m: float | None = None,
    assume_equal: bool = False,
) -> ElectricalFit:
    """Identify the electrical constants (module docstring).

    Parameters
    ----------
    records : Record or sequence of Record
        With the motion, ``force`` [N] and ``current`` [A]; ``voltage`` [V]
        too for ``mode="current"``. Fitted jointly.
    params : Parameters
        The device's five lumped parameters (one device).
    mode : {"current", "shunt"}
        A driven machine (``F_a = K_f i``, voltage measured) or one whose
        terminals are closed on ``R_ext`` (``F_a = -K_f i``).
    R_ext : float, optional
        The shunt resistance [ohm], required for ``mode="shunt"``.
    tau_m : float, optional
        The transmission [m/rad]; gives ``k_t`` and ``k_e``.
    assume_equal : bool
        For a shunt: take ``k_e = k_t`` (SI) to resolve ``K_e``, ``R``, ``L``.

    Returns
    -------
    ElectricalFit

    """
    raw = [records] if isinstance(records, Record) else list(records)
    if not raw:
        raise InputError("give at least one record")
    if mode not in ("current", "shunt"):
        raise InputError(f"mode = {mode!r} is not allowed: use current or shunt")
    if not isinstance(params, Parameters) or params.shape != ():
        raise InputError("params must be one device's Parameters")
    if mode == "shunt":
        if R_ext is None:
            raise InputError("mode = 'shunt' needs R_ext [ohm]")
        R_ext = float(validate_non_negative("R_ext", R_ext, "ohm"))
    if tau_m is not None:
        tau_m = float(validate_positive("tau_m", tau_m, "m/rad"))
    checked = [_Record(r, i, mode == "current") for i, r in enumerate(raw)]
    sign = 1.0 if mode == "current" else -1.0
    runs = [r.runs(params, sign) for r in checked]

    force_fit = _force_fit(checked, runs)
    K_f = float(force_fit.values[0])
    estimates = {"K_f": force_fit.estimate(0)}
    residual_rms = {"force": force_fit.residual_rms}
    fit = _circuit_fit(checked, runs, force_fit, mode)
    residual_rms["voltage" if mode == "current" else "current"] = fit.residual_rms
    estimates.update({name: fit.estimate(j) for j, name in enumerate(fit.names)})
    assumed: dict[str, str] = {}
    if mode == "shunt":
        assert R_ext is not None
        assumed = _shunt_constants(estimates, K_f, R_ext, assume_equal)
    if tau_m is not None:
        for rotary, linear in (("k_t", "K_f"), ("k_e", "K_e")):
            if linear in estimates:
                value, se, doubt = estimates[linear]
                estimates[rotary] = (value * tau_m, se * tau_m, doubt)
                if linear in assumed:
                    assumed[rotary] = assumed[linear]
    from scipy import stats  # slow to import: kept out of start-up

    t_force = float(stats.t.ppf(0.975, force_fit.dof))
    t_circuit = float(stats.t.ppf(0.975, fit.dof))
    return _result(mode, estimates, t_force, t_circuit, assumed, residual_rms)


def _force_fit(checked: list[_Record], runs: list[Array]) -> _Linear:
    """The force constant ``K_f`` and each record's initial state, jointly (module docstring)."""
    n = len(checked)
    columns, targets = [], []
    for k, (r, run) in enumerate(zip(checked, runs, strict=True)):
        block = np.zeros((r.time.size, 1 + 2 * n))
        block[:, 0] = run[1, 0]
        block[:, 1 + 2 * k] = run[2, 0]
        block[:, 2 + 2 * k] = run[3, 0]
        columns.append(block)
        targets.append(r.force - run[0, 0])
    return _least_squares(np.concatenate(columns), np.concatenate(targets), ("K_f",))


def _circuit_fit(
    checked: list[_Record], runs: list[Array], force_fit: _Linear, mode: str
) -> _Linear:
    """The electrical equation, fitted on the filtered signals (module docstring).

    ``v_eq`` of each record follows from the fitted force constant and
    initial state; a driven machine's voltage gives ``R``, ``L`` and
    ``K_e``, a shunt's current only the ratios to ``K_e``.
    """
    K_f = float(force_fit.values[0])
    v_eq = []
    for k, run in enumerate(runs):
        x0 = force_fit.values[1 + 2 * k : 3 + 2 * k]
        v_eq.append(run[0, 1] + K_f * run[1, 1] + x0[0] * run[2, 1] + x0[1] * run[3, 1])
    filtered = [
        _state_variable_filter(r.time, r.current, [r.current, s, r.voltage])
        for r, s in zip(checked, v_eq, strict=True)
    ]
    i = np.concatenate([f[0] for f in filtered])
    di = np.concatenate([f[1] for f in filtered])
    speed = np.concatenate([f[2] for f in filtered])
    if mode == "current":
        u = np.concatenate([f[3] for f in filtered])
        return _least_squares(np.column_stack([i, di, speed]), u, ("R", "L", "K_e"))
    return _least_squares(np.column_stack([i, di]), speed, ("R_total/K_e", "L/K_e"))


def _shunt_constants(
    estimates: dict[str, tuple[float, float, str]],
    K_f: float,
    R_ext: float,
    assume_equal: bool,
) -> dict[str, str]:
    """Add the shunt damping (and with ``k_e = k_t`` the absolute constants); their assumptions."""
    a, se_a, doubt_a = estimates["R_total/K_e"]
    # c_sh = K_f / a; relative errors add in quadrature (independent fits).
    c_sh = K_f / a if a != 0 else math.inf
    rel = math.hypot(estimates["K_f"][1] / abs(K_f), se_a / abs(a)) if a and K_f else math.inf
    estimates["c_sh"] = (c_sh, abs(c_sh) * rel, doubt_a or estimates["K_f"][2])
    if not assume_equal:
        return {}
    # k_e = k_t in SI, so K_e = K_f: the ratios become absolute values.
    b, se_b, doubt_b = estimates["L/K_e"]
    se_K = estimates["K_f"][1]
    estimates["K_e"] = (K_f, se_K, estimates["K_f"][2])
    estimates["R"] = (a * K_f - R_ext, math.hypot(se_a * K_f, a * se_K), doubt_a)
    estimates["L"] = (b * K_f, math.hypot(se_b * K_f, b * se_K), doubt_b)
    return {name: "assumes k_e = k_t (lossless conversion, SI units)" for name in ("K_e", "R", "L")}


def _result(
    mode: str,
    estimates: dict[str, tuple[float, float, str]],
    t_force: float,
    t_circuit: float,
    assumed: dict[str, str],
    residual_rms: dict[str, float],
) -> ElectricalFit:
    values, errors, intervals, identifiable, reasons = {}, {}, {}, {}, {}
    for name, (value, se, doubt) in estimates.items():
        t = t_force if name in ("K_f", "k_t") else t_circuit
        values[name], errors[name] = value, se
        intervals[name] = (value - t * se, value + t * se)
        why = ""
        if doubt:
            why = doubt
        elif not value > 0:
            why = f"the estimate {value:.3g} {CONSTANTS[name][0]} is not positive"
        elif t * se > 0.5 * value:
            # The same rule as the mechanical fit: an interval wider than a factor 3.
            why = (
                "its 95 % interval spans more than a factor 3 "
                f"({intervals[name][0]:.3g} to {intervals[name][1]:.3g})"
            )
        identifiable[name] = not why
        if why:
            reasons[name] = why
        elif name in assumed:
            reasons[name] = assumed[name]
    return ElectricalFit(mode, values, errors, intervals, identifiable, reasons, residual_rms)
