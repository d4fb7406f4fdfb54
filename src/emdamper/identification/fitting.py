"""What every fit of the wing shares: the parameters as logarithms, the solver, AIC, the report.

A fit (:mod:`~emdamper.identification.frequency_fit` of frequency-response
data, :mod:`~emdamper.identification.time_fit` of time records) is a
residual in the logarithms of the free parameters, solved by trust-region
least squares; this module holds what they do alike.

* **Parameters** are fitted as logarithms, so that values many decades
  apart are equally well conditioned; any subset can be fixed, and bounds
  apply in SI units. The rigid structure (``c_1 = inf``) simply has no
  ``c_1`` to fit. Where the user gives no bounds, a window of
  :data:`SEARCH_DECADES` either way of the start keeps the search finite.
* **Model selection** between the leaky and the rigid structures is by
  Akaike's criterion ``AIC = N ln(RSS/N) + 2 p``. The RSS is floored at
  rounding level (a relative residual of 1e-12), so that two fits that are
  both exact are told apart by their number of parameters.
* **Uncertainty**: ``Cov(log p) = s^2 (J^T J)^-1`` with
  ``s^2 = RSS/(N - p)`` for independent errors; for a correlated residual
  (a time record) the sandwich ``(J^T J)^-1 Var(J^T e) (J^T J)^-1`` with
  ``Var(J^T e)`` from the residual's smoothed spectrum
  (:func:`spectral_sandwich`). 95 % intervals ``exp(log p +/- t sigma)``
  (Student's ``t``); standard errors follow by the delta method. Each
  result says in ``FitResult.uncertainty_basis`` what its intervals
  assume.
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
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.display import Displayed, Table
from emdamper.errors import InputError
from emdamper.parameters import FIELDS, LARGEST, SMALLEST, Parameters, validate_value

__all__ = [
    "INDEPENDENT_ERRORS",
    "NAMES",
    "RESIDUAL_FLOOR",
    "SEARCH_DECADES",
    "FitResult",
    "LogProblem",
    "akaike",
    "check_choices",
    "check_settle",
    "log_bounds",
    "report",
    "solve",
    "spectral_sandwich",
]

Array = NDArray[np.float64]
#: The five lumped parameters, in the order of every fit: m_eq, c_eq, c_1, c_m, k_m.
NAMES = tuple(FIELDS)
#: A fit whose relative RMS residual is below this counts as exact (AIC floor).
RESIDUAL_FLOOR = 1e-12
#: Decades either way of the start that a parameter without bounds may move.
SEARCH_DECADES = 8.0
#: What ``s^2 (J'J)^-1`` assumes.
INDEPENDENT_ERRORS = (
    "independent errors of one spread on every point, the model right and the "
    "inputs exact; linearised at the estimate"
)


@dataclass(frozen=True, repr=False)
class FitResult(Displayed):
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
    uncertainty_basis : str
        What the standard errors and intervals assume, in one sentence.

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
    uncertainty_basis: str = ""

    def _table(self) -> Table:
        rows: list[tuple[str, object, str]] = []
        for name in FIELDS:
            value = float(getattr(self.parameters, name))
            low, high = self.confidence_95[name]
            mark = "" if self.identifiable[name] else ", NOT IDENTIFIABLE"
            text = f"{value:.6g} ± {self.standard_errors[name]:.3g} [{low:.4g}, {high:.4g}]{mark}"
            rows.append((name, text, FIELDS[name][0]))
        rows += [("residual_rms", self.residual_rms, "-"), ("points", self.points, "")]
        return Table(f"FitResult ({self.model}; value ± std. error [95 % interval])", rows)


class LogProblem:
    """A fit in the logarithms of the free parameters, the others held fixed.

    Subclasses add ``residual(theta)`` (and optionally ``jacobian(theta)``).

    Parameters
    ----------
    free : tuple of str
        The fitted parameters, in the order of ``theta``.
    fixed : mapping of str to float
        The held parameters [SI].

    """

    def __init__(self, free: tuple[str, ...], fixed: Mapping[str, float]):
        self.free, self.fixed = free, dict(fixed)

    def values(self, theta: Array) -> dict[str, float]:
        """Every parameter for the log-values ``theta`` of the free ones.

        Parameters
        ----------
        theta : numpy.ndarray
            ``log`` of each free parameter in its SI unit, in the order of ``free``.

        Returns
        -------
        dict of str to float
            The five parameters [SI], the fixed ones included.

        """
        values = dict(self.fixed)
        values.update({name: float(np.exp(t)) for name, t in zip(self.free, theta, strict=True)})
        return values


def solve(problem: Any, start: Array, bounds: tuple[Array, Array], max_nfev: int = 2000) -> Any:
    """Trust-region least squares of ``problem.residual`` from ``start``, within ``bounds``.

    Tolerances at rounding level, so that exact data are fitted exactly; the
    Jacobian is ``problem.jacobian`` when the problem has one, else 3-point
    differences.

    Parameters
    ----------
    problem : LogProblem
        Has ``residual(theta)`` (and optionally ``jacobian(theta)``).
    start : numpy.ndarray
        Starting log-parameters (clipped just inside the bounds).
    bounds : tuple of numpy.ndarray
        ``(low, high)`` of the log-parameters.
    max_nfev : int
        Most residual evaluations.

    Returns
    -------
    scipy.optimize.OptimizeResult
        scipy's result (``x``, ``cost``, ``jac``, ...).

    """
    from scipy import optimize  # slow to import: kept out of start-up

    start = np.clip(start, bounds[0] + 1e-9, bounds[1] - 1e-9)
    return optimize.least_squares(
        problem.residual,
        start,
        jac=getattr(problem, "jacobian", "3-point"),
        bounds=bounds,
        method="trf",
        # The scaling steers the trust region's path, not the optimum; each
        # tolerance is one of three stops at rounding level, so dropping one
        # leaves the others (mutants of these four lines cannot change a fit).
        x_scale="jac",  # pragma: no mutate
        ftol=1e-15,  # pragma: no mutate
        xtol=1e-15,  # pragma: no mutate
        gtol=1e-15,  # pragma: no mutate
        max_nfev=max_nfev,
    )


def log_bounds(
    free: tuple[str, ...], bounds: Mapping[str, tuple[float, float]], guess: Mapping[str, float]
) -> tuple[Array, Array]:
    """Bounds of the log-parameters where the user gives none.

    A default window of :data:`SEARCH_DECADES` either way of the start
    keeps the search among finite numbers (an unbounded step can overflow
    the model); a parameter that ends at its edge is flagged. ``c_1`` is
    capped at 1e9 times the damping scale: a leaky fit of rigid data drives
    it up without end, and beyond that cap it no longer changes the response.

    Parameters
    ----------
    free : tuple of str
        The fitted parameters, in order.
    bounds : mapping
        The user's bounds, ``name -> (low, high)`` [SI].
    guess : mapping
        The starting value of every parameter [SI].

    Returns
    -------
    low, high : numpy.ndarray
        Bounds of the log-parameters (``log`` of SI values), in the order of
        ``free``.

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
    # Never beyond the sizes a device may have (Parameters refuses them).
    floor, ceiling = math.log(SMALLEST), math.log(LARGEST)
    return np.clip(low, floor, ceiling), np.clip(high, floor, ceiling)


def report(
    result: Any,
    problem: Any,
    n_obs: int,
    band: tuple[float, float],
    model: str,
    bounds: tuple[Array, Array],
    points: int,
    meat: Array | None = None,
    basis: str = INDEPENDENT_ERRORS,
) -> FitResult:
    """Uncertainty and identifiability of a least-squares fit (module docstring).

    Parameters
    ----------
    result : scipy.optimize.OptimizeResult
        The solution (:func:`solve`): its ``x``, ``cost`` and ``jac``.
    problem : LogProblem
        The fit's problem: its ``free`` names and ``values(theta)``.
    n_obs : int
        Number of real residuals.
    band : tuple of float
        The measured band [Hz], for the resonance check.
    model : {"leaky", "rigid"}
        The structure fitted.
    bounds : tuple of numpy.ndarray
        The log-parameters' bounds (:func:`log_bounds`).
    points : int
        Number of samples, reported as is.
    meat : numpy.ndarray, optional
        ``Var(J'e)`` of correlated residuals (:func:`spectral_sandwich`);
        the covariance is then ``(J'J)^-1 Var(J'e) (J'J)^-1`` instead of
        ``s^2 (J'J)^-1``.
    basis : str
        The sentence that says what the intervals assume.

    Returns
    -------
    FitResult
        Values, standard errors, 95 % intervals, correlations and
        identifiability flags with their reasons.

    """
    free = problem.free
    values = problem.values(result.x)
    p = len(free)
    rss = float(2 * result.cost)
    residual_rms = math.sqrt(rss / n_obs)
    J = result.jac
    # The thin SVD; full_matrices changes only the left vectors, unused here.
    _, singular, Vt = np.linalg.svd(J, full_matrices=False)  # pragma: no mutate
    dof = max(1, n_obs - p)
    s2 = rss / dof
    # A direction below 1e-7 of the best-seen one is flat: no variance is
    # given to it (a fit has at least one free parameter, so singular[0]).
    tolerance = 1e-7 * singular[0]
    kept = singular > tolerance  # pragma: no mutate (>= differs only at equality)
    inverse = np.zeros_like(singular)
    inverse[kept] = singular[kept] ** -2.0
    pseudo_inverse = (Vt.T * inverse) @ Vt  # (J'J)^+
    cov = pseudo_inverse * s2 if meat is None else pseudo_inverse @ meat @ pseudo_inverse
    sigma_log = np.sqrt(np.maximum(np.diag(cov), 0.0))
    from scipy import stats  # slow to import: kept out of start-up

    t = float(stats.t.ppf(0.975, dof))
    standard_errors = {n: 0.0 for n in NAMES}
    confidence: dict[str, tuple[float, float]] = {n: (values[n], values[n]) for n in NAMES}
    for i, name in enumerate(free):
        standard_errors[name] = values[name] * sigma_log[i]
        # An unidentifiable parameter's interval may be unbounded: inf, not an error.
        spread = float(np.exp(min(t * sigma_log[i], 700.0)))
        confidence[name] = (values[name] / spread, values[name] * spread)
    # A flat direction's zero spread gives NaN correlations; the warnings
    # are silenced, the values are the same either way.
    with np.errstate(invalid="ignore", divide="ignore"):  # pragma: no mutate
        correlation = cov / np.outer(sigma_log, sigma_log)
    identifiable = {n: True for n in NAMES}
    reasons: dict[str, str] = {}

    def flag(name: str, why: str) -> None:
        if name in free and identifiable[name]:
            identifiable[name], reasons[name] = False, why

    for k in np.flatnonzero(~kept):
        for j in np.flatnonzero(np.abs(Vt[k]) > 0.1):  # pragma: no mutate (>=: equality only)
            flag(free[int(j)], "lies in a flat direction of the fit")
    for i, name in enumerate(free):
        if t * sigma_log[i] > math.log(3.0):  # pragma: no mutate (>=: equality only)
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
        uncertainty_basis=basis,
    )


def spectral_sandwich(X: Array, residual: Array, half_width: int = 8) -> Array:
    """``Var(X'e)`` for a stationary residual ``e``, independent of ``X``, with a smooth spectrum.

    ``Var(X'e) = sum_{t,s} x_t x_s^T gamma(t - s)``, which with ``2n``-point
    transforms (zero padding, so no wrap-around) is exactly
    ``(1 / 2n) sum_k Re(X_k^H X_k) S_k``, ``S_k`` being the transform of
    the autocovariance ``gamma``. Its estimate is the residual's
    periodogram ``|E_k|^2 / n``, smoothed over ``2 half_width + 1`` bins (a
    Daniell window) so that each bin averages several.

    Parameters
    ----------
    X : numpy.ndarray
        Regressors (or a Jacobian), shape ``(n, p)`` [any unit].
    residual : numpy.ndarray
        The residual, shape ``(n,)`` [any unit].
    half_width : int, optional
        Half-width of the smoothing window [bins]: 8 by default, so that each
        smoothed bin averages 17.

    Returns
    -------
    numpy.ndarray
        ``Var(X'e)``, shape ``(p, p)``.

    """
    n = residual.size
    E = np.fft.rfft(residual, 2 * n)
    Xf = np.fft.rfft(X, 2 * n, axis=0)
    power = np.abs(E) ** 2 / n
    # Mirrored ends keep the smoothed periodogram's length and level there.
    padded = np.concatenate([power[half_width:0:-1], power, power[-2 : -half_width - 2 : -1]])
    window = np.full(2 * half_width + 1, 1.0 / (2 * half_width + 1))
    smooth = np.convolve(padded, window, "valid")
    weight = np.full(E.size, 2.0)  # each inner rfft bin stands for its negative twin too
    weight[0] = weight[-1] = 1.0
    weighted = Xf * np.sqrt(weight * smooth / (2 * n))[:, None]
    return np.asarray(np.real(np.conj(weighted).T @ weighted))


def akaike(cost: float, n_obs: int, n_params: int) -> float:
    """Akaike's criterion of a least-squares fit, its residual floored.

    The floor is :data:`RESIDUAL_FLOOR` per observation, so that two exact
    fits are told apart by their number of parameters.

    Parameters
    ----------
    cost : float
        Half the residual sum of squares (scipy's ``cost``) [-].
    n_obs : int
        Number of real residuals.
    n_params : int
        Number of fitted parameters.

    Returns
    -------
    float
        ``N ln(RSS/N) + 2 p`` [-]; lower is better.

    """
    rss = max(2.0 * float(cost), n_obs * RESIDUAL_FLOOR**2)
    return n_obs * math.log(rss / n_obs) + 2 * n_params


def check_settle(settle: float) -> float:
    """Validate a fraction of a record left out.

    Parameters
    ----------
    settle : float
        The fraction [-].

    Returns
    -------
    float
        The fraction, in [0, 1).

    Raises
    ------
    InputError
        Outside [0, 1).

    """
    value = float(validate_value("settle", settle, "[-]", "in [0, 1)"))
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

    Parameters
    ----------
    model : {"auto", "leaky", "rigid"}
        The structure asked for.
    fixed : mapping or None
        Parameters held at given values [SI].
    bounds : mapping or None
        ``name -> (low, high)`` [SI].

    Returns
    -------
    model : str
        The structure.
    fixed : dict of str to float
        The fixed values, validated [SI].
    bounds : dict of str to (float, float)
        The bounds [SI].

    Raises
    ------
    InputError
        For an unknown structure or parameter name, or a bad value.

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
