"""Identification of the five lumped parameters from frequency-response data.

The data are samples of ``H_v`` (the uncontrolled impedance, ``F_a = 0``),
``c_t`` (with a known ``c_a`` and closure) or ``H_a``, possibly several sets
at once (several quantities, several ``c_a``).

The fit
-------
* **Parameters** are fitted as logarithms, so that values many decades
  apart are equally well conditioned; any subset can be fixed, and bounds
  apply in SI units. The rigid structure (``c_1 = inf``) simply has no
  ``c_1`` to fit.
* **Residual**: the complex error relative to the measured magnitude,
  ``w_i (H(j omega_i) - H_i) / |H_i|``, real and imaginary parts. Every
  point weighs by its relative error whatever its magnitude, and a
  measurement's standard deviation ``sigma_i`` enters as
  ``w_i = |H_i| / sigma_i``. This was chosen over log-magnitude and phase
  because it stays smooth through a magnitude's zero crossing and needs no
  phase unwrapping.
* **Automatic initial guess**, from the data alone:
  * the damping scale from the low- and high-frequency asymptotes
    (``H_v(0) = c_eq / (1 + c_eq/c_1)``, ``H_v(inf) ~ c_m``);
  * the natural frequency from the peak;
  * the mass from the peak height (``|H_v|_peak ~ m_eq^2 omega^2 /
    (c_eq + c_m)`` for a rigid device), and then ``k_m = m_eq omega^2``.
  When that fit is poor (a relative RMS residual above 1e-3), a multi-start
  stage restarts from guesses spread a factor of 10 either way.
* **Model selection** between the leaky and the rigid structures is by
  Akaike's criterion ``AIC = N ln(RSS/N) + 2 p``. The RSS is floored at
  rounding level (a relative residual of 1e-12), so that two fits that are
  both exact are told apart by their number of parameters.
* **Uncertainty**: ``Cov(log p) = s^2 (J^T J)^-1`` with
  ``s^2 = RSS/(N - p)``; 95 % intervals ``exp(log p +/- t sigma)`` (Student's
  ``t``). Standard errors follow by the delta method.
* **Identifiability**: a parameter is flagged, never presented as a
  confident number, when any of these holds:
  * it lies in a flat direction of ``J`` (singular value below 1e-7 of the
    largest);
  * its interval spans more than a factor of 3 either way;
  * it sits at a bound;
  * it is ``m_eq`` or ``k_m`` and the fitted natural frequency lies
    outside the measured band.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize, stats

from emdamper.errors import InputError
from emdamper.network import QUANTITIES, Closure, check_closure, check_gain, evaluate
from emdamper.parameters import FIELDS, Parameters, validate_value
from emdamper.signals import Record

__all__ = [
    "FitResult",
    "FrequencyData",
    "fit_frequency",
    "records_to_frequency",
    "synthesize_dyno",
    "synthesize_frequency",
]

Array = NDArray[np.float64]
NAMES = tuple(FIELDS)  # m_eq, c_eq, c_1, c_m, k_m
#: A fit whose relative RMS residual is below this counts as exact (AIC floor).
RESIDUAL_FLOOR = 1e-12
#: Decades either way of the start that a parameter without bounds may move.
SEARCH_DECADES = 8.0


@dataclass(frozen=True)
class FrequencyData:
    """Samples of one measured transfer function.

    Attributes
    ----------
    frequency_hz : numpy.ndarray
        [Hz], each > 0.
    response : numpy.ndarray
        Complex values (``H_v`` itself, not ``-H_v``) [N s/m or N/N].
    quantity : {"H_v", "c_t", "H_a"}
    c_a : float
        Damping-law gain of a ``c_t`` record [N s/m].
    closure : {"free-end", "machine"}
        Its closure.
    sigma : numpy.ndarray or None
        Standard deviation of each sample's complex error [same unit], if
        known; the relative error ``|H_i|`` otherwise weighs every point
        equally.

    """

    frequency_hz: Array
    response: NDArray[np.complex128]
    quantity: str
    c_a: float = 0.0
    closure: str = "free-end"
    sigma: Array | None = None

    def __post_init__(self) -> None:
        f = np.asarray(self.frequency_hz, dtype=float)
        z = np.asarray(self.response, dtype=complex)
        if f.ndim != 1 or f.shape != z.shape:
            raise InputError("frequency_hz and response must be 1-D arrays of the same length")
        if self.quantity not in QUANTITIES:
            raise InputError(
                f"quantity = {self.quantity!r} is not allowed: use one of {', '.join(QUANTITIES)}"
            )
        if not np.all(np.isfinite(f)) or np.any(f <= 0):
            raise InputError("every frequency_hz must be finite and > 0 [Hz]")
        if not np.all(np.isfinite(z)) or np.any(z == 0):
            raise InputError("every response value must be finite and non-zero")
        check_gain(self.c_a)
        check_closure(self.closure)
        object.__setattr__(self, "frequency_hz", f)
        object.__setattr__(self, "response", z)
        if self.sigma is not None:
            sigma = np.asarray(self.sigma, dtype=float)
            if sigma.shape != f.shape or not np.all(np.isfinite(sigma)) or np.any(sigma <= 0):
                raise InputError("sigma must have one finite, positive value per point")
            object.__setattr__(self, "sigma", sigma)

    def weights(self) -> Array:
        """``1/|H_i|`` or ``1/sigma_i``: the factor of each point's complex residual."""
        return 1.0 / (np.abs(self.response) if self.sigma is None else self.sigma)


def synthesize_frequency(
    params: Parameters,
    quantity: str,
    frequency_hz: ArrayLike,
    noise: float = 0.0,
    seed: int | np.random.Generator | None = None,
    c_a: float = 0.0,
    closure: Closure = "free-end",
) -> FrequencyData:
    """Frequency-response data of a device, with seeded relative noise.

    Each sample is ``H (1 + noise (n_1 + j n_2) / sqrt(2))`` with standard
    normal ``n_1``, ``n_2``: a complex error of relative RMS ``noise``.
    """
    noise = float(validate_value("noise", noise, "-", "finite and >= 0"))
    f = np.asarray(frequency_hz, dtype=float)
    clean = evaluate(params, quantity, 2j * np.pi * f, c_a, closure)  # type: ignore[arg-type]
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    error = (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)) / math.sqrt(2.0)
    sigma = noise * np.abs(clean) if noise > 0 else None
    return FrequencyData(f, clean * (1 + noise * error), quantity, c_a, closure, sigma)


@dataclass(frozen=True)
class FitResult:
    """The identified device and what the data could tell about it.

    Attributes
    ----------
    model : {"leaky", "rigid"}
        The structure chosen (by AIC when both were fitted).
    parameters : Parameters
        The fitted (and fixed) values; ``c_1 = inf`` for the rigid model.
    standard_errors : dict of str to float
        Per fitted parameter [its unit]; 0 for fixed ones.
    confidence_95 : dict of str to (float, float)
        95 % intervals [its unit].
    correlation : numpy.ndarray
        Correlation of the fitted log-parameters, in the order of
        ``fitted``.
    fitted : tuple of str
        The parameters that were fitted.
    identifiable : dict of str to bool
        Whether the data determine each parameter (module docstring).
    reasons : dict of str to str
        Why a parameter is not identifiable.
    residual_rms : float
        RMS of the weighted residual (real and imaginary parts): relative
        [-] without ``sigma``, in standard deviations with it (about
        ``1/sqrt(2)`` for a right model).
    aic : dict of str to float
        The criterion of each structure fitted.
    points : int
        Number of complex samples.

    """

    model: str
    parameters: Parameters
    standard_errors: dict[str, float]
    confidence_95: dict[str, tuple[float, float]]
    correlation: Array
    fitted: tuple[str, ...]
    identifiable: dict[str, bool]
    reasons: dict[str, str]
    residual_rms: float
    aic: dict[str, float] = field(default_factory=dict)
    points: int = 0


def _as_list(data: FrequencyData | Sequence[FrequencyData]) -> list[FrequencyData]:
    items = [data] if isinstance(data, FrequencyData) else list(data)
    if not items:
        raise InputError("give at least one frequency-response data set")
    for item in items:
        if not isinstance(item, FrequencyData):
            raise InputError("every data set must be a FrequencyData")
    if sum(d.frequency_hz.size for d in items) < 6:
        raise InputError("the data must have at least 6 points to determine 5 parameters")
    # Each frequency carries two numbers (real and imaginary) per quantity, and
    # the network's response is fixed by a few of its frequencies only when they
    # differ: five parameters need at least three distinct frequencies.
    distinct = np.unique(np.concatenate([d.frequency_hz for d in items])).size
    if distinct < 3:
        raise InputError(
            f"the data have {distinct} distinct frequencies; 5 parameters need at least 3"
        )
    return items


def _initial_guess(items: list[FrequencyData]) -> dict[str, float]:
    """Parameters from the data's asymptotes and resonance (module docstring)."""
    impedance = [d for d in items if d.quantity != "H_a"] or items
    data = max(impedance, key=lambda d: d.frequency_hz.size)
    order = np.argsort(data.frequency_hz)
    f, z = data.frequency_hz[order], data.response[order]
    gain = data.c_a if data.quantity == "c_t" else 0.0
    if data.quantity == "H_a":
        scale = 1.0  # H_a has no absolute scale: a unit damping scale
        c_eq, c_m = scale, 0.1 * scale
    else:
        c_eq = max(abs(z[0].real) - gain, 1e-3 * abs(z[0]))
        c_m = max(abs(z[-1].real), 1e-3 * abs(z[-1]))
    peak = int(np.argmax(np.abs(z)))
    omega = 2 * math.pi * f[peak]
    if data.quantity == "H_a":
        m_eq = (c_eq + c_m) * abs(z[peak]) / omega
    else:
        m_eq = math.sqrt(abs(z[peak]) * (c_eq + c_m)) / omega
    k_m = m_eq * omega**2
    c_1 = 30.0 * max(c_eq, m_eq * omega)
    return {"m_eq": m_eq, "c_eq": c_eq, "c_1": c_1, "c_m": c_m, "k_m": k_m}


class LogProblem:
    """A fit in the logarithms of the free parameters, the others held fixed."""

    def __init__(self, free: tuple[str, ...], fixed: Mapping[str, float]):
        self.free, self.fixed = free, dict(fixed)

    def values(self, theta: Array) -> dict[str, float]:
        """Every parameter [SI] for the log-values ``theta`` of the free ones."""
        values = dict(self.fixed)
        values.update({name: float(np.exp(t)) for name, t in zip(self.free, theta, strict=True)})
        return values


class _Problem(LogProblem):
    """The residual of a frequency-response fit."""

    def __init__(
        self, items: list[FrequencyData], free: tuple[str, ...], fixed: Mapping[str, float]
    ):
        super().__init__(free, fixed)
        self.items = items
        self.weights = [d.weights() for d in items]

    def residual(self, theta: Array) -> Array:
        p = Parameters(**self.values(theta))
        parts = []
        for d, w in zip(self.items, self.weights, strict=True):
            model = evaluate(p, d.quantity, 2j * np.pi * d.frequency_hz, d.c_a, d.closure)  # type: ignore[arg-type]
            error = w * (model - d.response)
            parts += [error.real, error.imag]
        return np.concatenate(parts)


def solve(problem: Any, start: Array, bounds: tuple[Array, Array], max_nfev: int = 2000) -> Any:
    """Trust-region least squares of ``problem.residual`` from ``start``, within ``bounds``.

    Tolerances at rounding level, so that exact data are fitted exactly; the
    Jacobian is ``problem.jacobian`` when the problem has one, else 3-point
    differences.
    """
    start = np.clip(start, bounds[0] + 1e-9, bounds[1] - 1e-9)
    return optimize.least_squares(
        problem.residual,
        start,
        jac=getattr(problem, "jacobian", "3-point"),
        bounds=bounds,
        method="trf",
        x_scale="jac",
        ftol=1e-15,
        xtol=1e-15,
        gtol=1e-15,
        max_nfev=max_nfev,
    )


def _log_bounds(
    free: tuple[str, ...], bounds: Mapping[str, tuple[float, float]], guess: Mapping[str, float]
) -> tuple[Array, Array]:
    """Bounds of the log-parameters where the user gives none.

    A default window of :data:`SEARCH_DECADES` either way of the start
    keeps the search among finite numbers (an unbounded step can overflow
    the model); a parameter that ends at its edge is flagged. ``c_1`` is
    capped at 1e9 times the damping scale: a leaky fit of rigid data drives
    it up without end, and beyond that cap it no longer changes the response.
    """
    window = SEARCH_DECADES * math.log(10.0)
    low = np.array(
        [
            math.log(bounds[n][0])
            if n in bounds and bounds[n][0] > 0
            else math.log(guess[n]) - window
            for n in free
        ]
    )
    high = np.array(
        [
            math.log(bounds[n][1])
            if n in bounds and math.isfinite(bounds[n][1])
            else math.log(guess[n]) + window
            for n in free
        ]
    )
    if "c_1" in free and "c_1" not in bounds:
        scale = max(guess["c_eq"], math.sqrt(guess["k_m"] * guess["m_eq"]))
        high[free.index("c_1")] = math.log(1e9 * scale)
    return low, high


def _fit_structure(
    items: list[FrequencyData],
    rigid: bool,
    fixed: Mapping[str, float],
    bounds: Mapping[str, tuple[float, float]],
    guess: Mapping[str, float],
) -> tuple[Any, _Problem, tuple[Array, Array]]:
    fixed = dict(fixed)
    if rigid:
        fixed["c_1"] = math.inf
    free = tuple(n for n in NAMES if n not in fixed)
    problem = _Problem(items, free, fixed)
    low, high = _log_bounds(free, bounds, guess)
    start = np.log(np.array([guess[n] for n in free]))
    best = solve(problem, start, (low, high))
    points = sum(d.frequency_hz.size for d in items)
    # Poor: a relative RMS residual above 1e-3, or above 3 standard deviations.
    poor = 3.0 if any(d.sigma is not None for d in items) else 1e-3
    if math.sqrt(2 * best.cost / (2 * points)) > poor:
        # A poor start: restart from guesses spread a decade either way.
        for factors in ((10.0, 10.0), (0.1, 0.1), (10.0, 1.0), (0.1, 1.0), (1.0, 10.0), (1.0, 0.1)):
            trial = start.copy()
            for name, factor in zip(("m_eq", "k_m"), factors, strict=True):
                if name in free:
                    trial[free.index(name)] += math.log(factor)
            result = solve(problem, trial, (low, high))
            if result.cost < best.cost:
                best = result
    return best, problem, (low, high)


def _report(
    result: Any,
    problem: Any,
    n_obs: int,
    band: tuple[float, float],
    model: str,
    bounds: tuple[Array, Array],
    points: int,
) -> FitResult:
    """Uncertainty and identifiability of a least-squares fit (module docstring).

    ``problem`` has ``free`` (the fitted names) and ``values(theta)``;
    ``n_obs`` counts the real residuals and ``band`` is the measured band [Hz].
    """
    free = problem.free
    values = problem.values(result.x)
    p = len(free)
    rss = float(2 * result.cost)
    residual_rms = math.sqrt(rss / n_obs)
    J = result.jac
    _, singular, Vt = np.linalg.svd(J, full_matrices=False)
    dof = max(1, n_obs - p)
    s2 = rss / dof
    tolerance = 1e-7 * (singular[0] if singular.size else 1.0)
    inverse = np.where(
        singular > tolerance, 1.0 / np.where(singular > tolerance, singular, 1.0) ** 2, 0.0
    )
    cov = (Vt.T * inverse) @ Vt * s2
    sigma_log = np.sqrt(np.maximum(np.diag(cov), 0.0))
    t = float(stats.t.ppf(0.975, dof))
    standard_errors = {n: 0.0 for n in NAMES}
    confidence: dict[str, tuple[float, float]] = {n: (values[n], values[n]) for n in NAMES}
    for i, name in enumerate(free):
        standard_errors[name] = values[name] * sigma_log[i]
        # An unidentifiable parameter's interval may be unbounded: inf, not an error.
        spread = float(np.exp(min(t * sigma_log[i], 700.0)))
        confidence[name] = (values[name] / spread, values[name] * spread)
    with np.errstate(invalid="ignore", divide="ignore"):
        correlation = cov / np.outer(sigma_log, sigma_log)
    identifiable = {n: True for n in NAMES}
    reasons: dict[str, str] = {}

    def flag(name: str, why: str) -> None:
        if name in free and identifiable[name]:
            identifiable[name], reasons[name] = False, why

    for k in np.flatnonzero(singular <= tolerance):
        for j in np.flatnonzero(np.abs(Vt[k]) > 0.1):
            flag(free[int(j)], "lies in a flat direction of the fit")
    for i, name in enumerate(free):
        if t * sigma_log[i] > math.log(3.0):
            flag(
                name,
                "its 95 % interval spans more than a factor 3 "
                f"({confidence[name][0]:.3g} to {confidence[name][1]:.3g})",
            )
        if result.x[i] <= bounds[0][i] + 1e-6 or result.x[i] >= bounds[1][i] - 1e-6:
            flag(name, "sits at a bound")
    fitted = Parameters(**values)
    f_n = math.sqrt(fitted.k_m / fitted.m_eq) / (2 * math.pi)
    if not band[0] <= f_n <= band[1]:
        for name in ("m_eq", "k_m"):
            flag(name, f"the natural frequency {f_n:.3g} Hz lies outside the measured band")
    return FitResult(
        model=model,
        parameters=fitted,
        standard_errors=standard_errors,
        confidence_95=confidence,
        correlation=correlation,
        fitted=free,
        identifiable=identifiable,
        reasons=reasons,
        residual_rms=residual_rms,
        points=points,
    )


def akaike(cost: float, n_obs: int, n_params: int) -> float:
    """Akaike's criterion of a least-squares fit (``cost`` = RSS / 2), RSS floored.

    The floor is :data:`RESIDUAL_FLOOR` per observation, so that two exact
    fits are told apart by their number of parameters.
    """
    rss = max(2.0 * float(cost), n_obs * RESIDUAL_FLOOR**2)
    return n_obs * math.log(rss / n_obs) + 2 * n_params


def check_settle(settle: float) -> float:
    """A fraction of a record left out [-], in [0, 1)."""
    value = float(validate_value("settle", settle, "-", "in [0, 1)"))
    if value >= 1.0:
        raise InputError(f"settle = {value!r} [-] is not allowed: it must be in [0, 1)")
    return value


def check_choices(
    model: str,
    fixed: Mapping[str, float] | None,
    bounds: Mapping[str, tuple[float, float]] | None,
) -> tuple[str, dict[str, float], dict[str, tuple[float, float]]]:
    """Validate a fit's structure, fixed values and bounds.

    A fixed ``c_1 = inf`` is the rigid structure: it comes back as
    ``model = "rigid"`` with ``c_1`` removed from ``fixed``.
    """
    if model not in ("auto", "leaky", "rigid"):
        raise InputError(f"model = {model!r} is not allowed: use auto, leaky or rigid")
    fixed = dict(fixed or {})
    bounds = dict(bounds or {})
    for name in [*fixed, *bounds]:
        if name not in NAMES:
            raise InputError(f"unknown parameter {name!r}: the parameters are {', '.join(NAMES)}")
    for name, value in fixed.items():
        unit, allowed, lower, inclusive, allow_inf = FIELDS[name]
        fixed[name] = float(validate_value(name, value, unit, allowed, lower, inclusive, allow_inf))
    if "c_1" in fixed and math.isinf(fixed["c_1"]):
        model = "rigid"
        del fixed["c_1"]
    return model, fixed, bounds


def fit_frequency(
    data: FrequencyData | Sequence[FrequencyData],
    model: str = "auto",
    fixed: Mapping[str, float] | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    guess: Mapping[str, float] | None = None,
) -> FitResult:
    """Identify the lumped parameters from frequency-response data.

    Parameters
    ----------
    data : FrequencyData or sequence of FrequencyData
        One or several data sets, fitted jointly.
    model : {"auto", "leaky", "rigid"}
        The structure; ``auto`` fits both and keeps the lower AIC.
    fixed : mapping, optional
        Parameters held at given values [SI].
    bounds : mapping, optional
        ``name -> (low, high)`` [SI].
    guess : mapping, optional
        Initial values replacing the automatic guess, name by name [SI].

    Returns
    -------
    FitResult

    """
    items = _as_list(data)
    model, fixed, bounds = check_choices(model, fixed, bounds)
    start = {**_initial_guess(items), **dict(guess or {})}
    if all(d.quantity == "H_a" for d in items) and fixed:
        # H_a has no absolute scale (scaling every parameter leaves it
        # unchanged): take the scale from a fixed parameter.
        name = next(iter(fixed))
        factor = fixed[name] / start[name]
        start = {k: v * factor for k, v in start.items()}
    start.update(fixed)
    structures = ("leaky", "rigid") if model == "auto" else (model,)
    fits: dict[str, FitResult] = {}
    points = sum(d.frequency_hz.size for d in items)
    aic: dict[str, float] = {}
    for structure in structures:
        result, problem, limits = _fit_structure(items, structure == "rigid", fixed, bounds, start)
        f_all = np.concatenate([d.frequency_hz for d in items])
        band = (float(f_all.min()), float(f_all.max()))
        fits[structure] = _report(result, problem, 2 * points, band, structure, limits, points)
        aic[structure] = akaike(result.cost, 2 * points, len(problem.free))
    chosen = min(aic, key=aic.__getitem__)
    best = fits[chosen]
    return replace(best, aic=aic)


def _phasor(t: Array, signal: Array, omega: float) -> tuple[complex, float]:
    """Least-squares ``a + Re(X e^{j omega t})`` of a record, and the residual RMS."""
    basis = np.column_stack([np.ones_like(t), np.cos(omega * t), -np.sin(omega * t)])
    coefficients, *_ = np.linalg.lstsq(basis, signal, rcond=None)
    residual = signal - basis @ coefficients
    return complex(coefficients[1], coefficients[2]), float(np.sqrt(np.mean(residual**2)))


def _frequency_of(t: Array, speed: Array) -> float:
    """The dominant frequency of a record [Hz]: the periodogram's peak, refined.

    The refinement minimises the sine fit's residual over a bin either side
    (a bounded scalar search), so records need not hold whole cycles. (The
    fitted amplitude is not the criterion: off the true frequency it can
    grow while the fit worsens.)
    """
    dt = float(t[1] - t[0])
    spectrum = np.abs(np.fft.rfft(speed - speed.mean()))
    f = np.fft.rfftfreq(t.size, dt)
    k = int(np.argmax(spectrum[1:]) + 1)
    width = f[1]
    result = optimize.minimize_scalar(
        lambda x: _phasor(t, speed, 2 * math.pi * x)[1],
        bounds=(max(f[k] - width, width / 2), f[k] + width),
        method="bounded",
        options={"xatol": 1e-10 * f[k]},
    )
    return float(result.x)


def records_to_frequency(records: Sequence[Record], settle: float = 0.5) -> FrequencyData:
    """The transfer-function route: ``H_v`` at each sinusoidal record's frequency.

    Each record (a :class:`~emdamper.signals.Record` with ``force``, and no
    actuator force: ``F_a = 0``) is a sinusoidal test at one frequency. On
    its last ``1 - settle`` of the samples (the steady state), a least-squares
    sine fit gives the phasors of the speed ``V`` and of the force ``F``, so
    ``H_v = -F/V``; the fit's residuals give the point's standard deviation,
    ``|H| sqrt(2/N) sqrt((s_F/|F|)^2 + (s_V/|V|)^2)``.

    Parameters
    ----------
    records : sequence of Record
        Sinusoidal tests; a record of displacement alone is differentiated.
    settle : float
        Fraction of each record's duration discarded as the transient [-].

    Returns
    -------
    FrequencyData
        ``H_v`` [N s/m] at the estimated frequencies, sorted, with ``sigma``.

    Raises
    ------
    InputError
        For a record without force, with an actuator force, or with fewer
        than 16 steady samples.

    """
    settle = check_settle(settle)
    frequencies, values, sigmas = [], [], []
    for number, record in enumerate(records):
        if record.force is None:
            raise InputError(f"record {number}: a fit needs the measured force (column force [N])")
        if record.actuator_force is not None and np.any(record.actuator_force != 0):
            raise InputError(
                f"record {number}: H_v needs F_a = 0; this record has an actuator force"
            )
        t = np.asarray(record.time, dtype=float)
        if record.velocity is not None:
            speed = np.asarray(record.velocity, dtype=float)
        else:
            speed = np.gradient(np.asarray(record.displacement, dtype=float), t)
        keep = t >= t[0] + settle * (t[-1] - t[0])
        if keep.sum() < 16:
            raise InputError(f"record {number}: fewer than 16 steady samples")
        frequency = _frequency_of(t[keep], speed[keep])
        cycles = frequency * (t[keep][-1] - t[keep][0])
        if cycles < 2.0:
            raise InputError(
                f"record {number}: its steady part holds {cycles:.3g} cycles of "
                f"{frequency:.4g} Hz; a sine fit needs at least 2"
            )
        omega = 2 * math.pi * frequency
        V, s_v = _phasor(t[keep], speed[keep], omega)
        F, s_f = _phasor(t[keep], np.asarray(record.force, dtype=float)[keep], omega)
        H = -F / V
        n = int(keep.sum())
        sigma = abs(H) * math.sqrt(2.0 / n) * math.hypot(s_f / abs(F), s_v / abs(V))
        frequencies.append(frequency)
        values.append(H)
        sigmas.append(max(sigma, 1e-12 * abs(H)))
    order = np.argsort(frequencies)
    return FrequencyData(
        np.array(frequencies)[order],
        np.array(values)[order],
        "H_v",
        sigma=np.array(sigmas)[order],
    )


def synthesize_dyno(
    params: Parameters,
    amplitude: float,
    frequencies_hz: ArrayLike,
    noise: float = 0.0,
    seed: int | np.random.Generator | None = None,
    cycles: int = 8,
    samples_per_cycle: int = 256,
) -> list[Record]:
    """Damper-dynamometer records of a device with seeded measurement noise.

    Each record holds ``cycles`` steady cycles of ``x = X sin(2 pi f t)``
    (:func:`emdamper.dyno.dyno`), with Gaussian noise of RMS ``noise``
    relative to each signal's RMS added to the displacement, the speed and
    the force.

    Parameters
    ----------
    params : Parameters
        The device.
    amplitude : float
        Displacement amplitude ``X`` [m].
    frequencies_hz : array_like
        Test frequencies [Hz], one record each.
    noise : float
        Relative RMS noise [-] (0: exact records).
    seed : int, Generator or None
        Seed of the noise.
    cycles, samples_per_cycle : int
        Length and resolution of each record.

    Returns
    -------
    list of Record
        With ``velocity``, ``displacement`` and ``force``.

    """
    from emdamper.dyno import dyno  # the time-stepping engine, loaded on use

    noise = float(validate_value("noise", noise, "-", "finite and >= 0"))
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    test = dyno(params, amplitude, frequencies_hz, samples_per_cycle=samples_per_cycle)
    records = []
    for frequency, loop in zip(test.frequency_hz, test.loops, strict=True):
        period = 1.0 / frequency
        pieces = {
            k: np.concatenate([v[:-1]] * cycles + [v[-1:]]) for k, v in loop.items() if k != "time"
        }
        t = np.arange(pieces["force"].size) * (period / samples_per_cycle)
        records.append(
            Record(
                t,
                noisy(pieces["velocity"], noise, rng),
                noisy(pieces["displacement"], noise, rng),
                None,
                noisy(pieces["force"], noise, rng),
            )
        )
    return records


def noisy(values: ArrayLike | None, noise: float, rng: np.random.Generator) -> Any:
    """``values`` plus Gaussian noise of RMS ``noise`` times their RMS; None stays None."""
    if values is None:
        return None
    values = np.asarray(values, dtype=float)
    scale = noise * math.sqrt(float(np.mean(values**2)))
    return np.asarray(values + scale * rng.standard_normal(values.shape))
