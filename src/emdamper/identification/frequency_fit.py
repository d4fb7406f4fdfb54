"""Identification of the five lumped parameters from frequency-response data.

The data are samples of ``H_v`` (the uncontrolled impedance, ``F_a = 0``),
``c_t`` (with a known ``c_a`` and closure) or ``H_a``, possibly several sets
at once (several quantities, several ``c_a``). The parameters, the solver,
the structure selection, the uncertainty and the identifiability checks are
those of :mod:`~emdamper.identification.fitting`; what is particular to
frequency-response data:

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
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.identification.fitting import (
    NAMES,
    FitResult,
    LogProblem,
    akaike,
    check_choices,
    log_bounds,
    report,
    solve,
)
from emdamper.network import QUANTITIES, check_closure, check_gain, transfer_function
from emdamper.parameters import Parameters

__all__ = ["FrequencyData", "fit_frequency"]

Array = NDArray[np.float64]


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
        """The factor of each point's complex residual.

        Returns
        -------
        numpy.ndarray
            ``1/|H_i|`` without ``sigma``, ``1/sigma_i`` with it [1 over the
            response's unit].

        """
        return 1.0 / (np.abs(self.response) if self.sigma is None else self.sigma)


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


class _Problem(LogProblem):
    """The residual of a frequency-response fit, and its exact Jacobian.

    Every coefficient of the numerator ``N`` and the denominator ``D`` is
    affine in each of ``m_eq``, ``c_eq``, ``1/c_1``, ``c_m`` and ``k_m``
    taken alone (:mod:`emdamper.network`). So doubling one of them, ``q``,
    changes a coefficient by exactly ``q`` times its derivative: the
    coefficients of the design with ``q`` doubled, less the design's, are
    ``q dN/dq`` and ``q dD/dq`` with no truncation error, and
    ``dH/d log q = (q N' D - N q D') / D^2``. The log of ``c_1`` is minus the
    log of ``1/c_1``. One family of ``1 + free`` designs gives the residual
    and every column at once; the solver asks for both at the same point,
    which is evaluated once.
    """

    def __init__(
        self, items: list[FrequencyData], free: tuple[str, ...], fixed: Mapping[str, float]
    ):
        super().__init__(free, fixed)
        self.items = items
        self.weights = [d.weights() for d in items]
        self.s: list[NDArray[np.complex128]] = [
            np.asarray(2j * np.pi * d.frequency_hz, dtype=np.complex128) for d in items
        ]
        self._last: tuple[bytes, Array, Array] | None = None

    def _family(self, theta: Array) -> Parameters:
        # Design 0 at theta; design i + 1 with free parameter i doubled (c_1 halved).
        values = self.values(theta)
        columns = {n: np.full(len(self.free) + 1, values[n]) for n in NAMES}
        for i, name in enumerate(self.free):
            columns[name][i + 1] *= 0.5 if name == "c_1" else 2.0
        # Within the fit's bounds, and the fixed values checked: no checks per call.
        return Parameters.assume_valid(**{n: c[:, None] for n, c in columns.items()})

    def _evaluate(self, theta: Array) -> tuple[Array, Array]:
        key = np.asarray(theta, dtype=float).tobytes()
        if self._last is not None and self._last[0] == key:
            return self._last[1], self._last[2]
        family = self._family(theta)
        sign = np.array([-1.0 if n == "c_1" else 1.0 for n in self.free])[:, None]
        residuals, columns = [], []
        for d, w, s in zip(self.items, self.weights, self.s, strict=True):
            rational = transfer_function(family, d.quantity, d.c_a, d.closure)  # type: ignore[arg-type]
            num, den = rational.numerator[:, 0], rational.denominator[:, 0]  # (1 + free, 3)
            N, D = _horner(num[0], s), _horner(den[0], s)
            dN, dD = _horner(num[1:] - num[0], s), _horner(den[1:] - den[0], s)
            error = w * (N / D - d.response)
            slope = sign * w * (dN * D - N * dD) / D**2  # (free, points)
            residuals += [error.real, error.imag]
            columns += [slope.real, slope.imag]
        residual = np.concatenate(residuals)
        jacobian = np.ascontiguousarray(np.concatenate(columns, axis=1).T)
        self._last = (key, residual, jacobian)
        return residual, jacobian

    def residual(self, theta: Array) -> Array:
        return self._evaluate(theta)[0]

    def jacobian(self, theta: Array) -> Array:
        return self._evaluate(theta)[1]


def _horner(coefficients: Array, s: NDArray[np.complex128]) -> NDArray[np.complex128]:
    """Degree-2 polynomials (rows of ``[c2, c1, c0]``, or one) at every ``s``."""
    c = coefficients[..., None]
    value: NDArray[np.complex128] = (c[..., 0, :] * s + c[..., 1, :]) * s + c[..., 2, :]
    return value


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
    low, high = log_bounds(free, bounds, guess)
    start = np.log(np.array([guess[n] for n in free]))
    best = solve(problem, start, (low, high))
    points = sum(d.frequency_hz.size for d in items)
    # Poor: a relative RMS residual above 1e-3, or above 3 standard deviations,
    # that is structure rather than noise.
    poor = 3.0 if any(d.sigma is not None for d in items) else 1e-3
    if math.sqrt(2 * best.cost / (2 * points)) > poor and _systematic(items, best.fun):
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


def _systematic(items: list[FrequencyData], residual: Array) -> bool:
    """Whether a fit's residual is structure (a wrong minimum) rather than noise.

    Noise leaves residuals that are uncorrelated from one frequency to the
    next (a lag-one correlation within about ``1/sqrt(points)`` of zero); a
    fit stuck in the wrong minimum leaves a smooth, systematic error
    (correlation near 1). Half-way between is the line.
    """
    series, start = [], 0
    for d in items:
        order = np.argsort(d.frequency_hz)
        size = d.frequency_hz.size
        series += [
            residual[start : start + size][order],
            residual[start + size : start + 2 * size][order],
        ]
        start += 2 * size
    lagged = sum(float(np.dot(e[1:], e[:-1])) for e in series)
    total = sum(float(np.dot(e, e)) for e in series)
    return total > 0 and lagged > 0.5 * total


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
        fits[structure] = report(result, problem, 2 * points, band, structure, limits, points)
        aic[structure] = akaike(result.cost, 2 * points, len(problem.free))
    chosen = min(aic, key=aic.__getitem__)
    best = fits[chosen]
    return replace(best, aic=aic)
