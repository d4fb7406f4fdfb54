"""Identification from time records: the direct route.

The transfer-function route (:func:`emdamper.identification.spectra.records_to_frequency`)
reduces each sinusoidal record to one phasor; it is the better conditioned
route for a classic dynamometer test. Records of any other motion (a sweep,
band-limited noise, a measured road input) and records with a known
actuator force are fitted directly: the force simulated for the measured
motion (and actuator force) is compared with the measured force, sample by
sample.

The fit
-------
* **Start**: the frequency route gives the starting point — phasors of the
  sinusoidal records without actuator force, and for the others the ``H1``
  estimate of ``H_v`` (Welch spectra; with an actuator force the
  two-input estimate that separates ``H_v`` from ``H_a``), kept where the
  (multiple) coherence exceeds 0.9. So no user guess is needed.
* **Residual**: ``(F_sim - F_meas) / rms(F_meas)`` over each record's
  samples, after the free response of the record's unknown initial state
  has been projected out: a real device does not start at rest, and its
  force is linear in the initial state (``delta``, ``v_eq``), so that state
  is solved for by linear least squares inside every residual evaluation
  (variable projection). No settling time needs to be thrown away; a
  ``settle`` fraction can still be left out. Every record counts by its
  relative error, whatever its force level.
* **Parameters** as logarithms, fixed subsets, bounds, the two structures
  and AIC exactly as in :mod:`emdamper.identification`; the Jacobian is a
  central difference computed in one batched simulation per record.
* **Uncertainty**: the residual of a time record is not white. Noise on
  the measured motion reaches it through the device (the motion noise times
  ``H_v``, coloured by the device's response), and force noise on a real
  rig is seldom white either. ``s^2 (J'J)^-1``, which
  counts every sample as an independent observation, then understates the
  spread many times over (with 1 % noise on the motion, 95 % intervals
  held the truth about half the time). The covariance is the sandwich
  ``(J'J)^-1 Var(J'e) (J'J)^-1``, ``Var(J'e)`` from each record's smoothed
  residual spectrum (:func:`~emdamper.identification.fitting.spectral_sandwich`),
  the records independent of each other. Monte Carlo over 300 records of
  the ROT with 1 % noise gives 94 % to 96 % coverage with noise on the
  force, on the motion or on both (``tests/test_time_fit_coverage.py``).
* **Identifiability** as in :mod:`emdamper.identification`; the "measured
  band" of the resonance check is the band the start used (where the
  records carry coherent excitation).

Noise on the measured motion is an error in the input: it also biases an
output-error fit a little towards a device that passes less of the noise,
by about a tenth of a standard error in that Monte Carlo; the intervals do
not hold that bias, and ``FitResult.uncertainty_basis`` says what they
assume.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper._threads import one_blas_thread
from emdamper.errors import InputError
from emdamper.identification.fitting import (
    NAMES,
    FitResult,
    LogProblem,
    akaike,
    check_choices,
    check_settle,
    log_bounds,
    report,
    solve,
    spectral_sandwich,
)
from emdamper.identification.frequency_fit import fit_frequency
from emdamper.identification.spectra import (
    SETTLE_PHASOR,
    Steady,
    as_records,
    records_to_frequency,
    sinusoidal_records,
    start_data,
)
from emdamper.parameters import Parameters
from emdamper.simulation.absorber import simulate
from emdamper.simulation.signals import Record

__all__ = ["fit_time"]

Array = NDArray[np.float64]
#: Relative step of the central-difference Jacobian, in log-parameters.
STEP = 1e-5
#: What the direct route's intervals assume.
SANDWICH_BASIS = (
    "errors on the measured force and motion, stationary within each record and "
    "independent between records, of any smooth spectrum (a sandwich over the "
    "residual's spectrum); the model right; linearised at the estimate"
)


def _responses(record: Steady, params: Parameters) -> Array:
    """Forced and free responses [N] of a record, shape ``params.shape + (3, samples)``.

    Row 0 is the force for the record's inputs from rest; rows 1 and 2
    the free responses to a unit initial ``delta`` [m] and ``v_eq``
    [m/s]. ``params`` is a family of shape ``(N, 1)``.
    """

    def with_free_runs(values: Array | None) -> Array | None:
        if values is None:
            return None
        return np.concatenate([values[None, :], np.zeros((2, values.size))])

    run = simulate(
        params,
        record.time,
        velocity=with_free_runs(record.velocity),
        displacement=None if record.velocity is not None else with_free_runs(record.displacement),
        actuator_force=with_free_runs(record.actuator_force),
        initial_state=np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]),
        energy=False,
        outputs=["F"],
    )
    return np.asarray(run.signals["F"])


def _without(error: Array, first: Array, second: Array) -> Array:
    """``error`` less its projection on the span of two free responses, row by row.

    The free responses to a unit initial ``delta`` and ``v_eq`` stand for
    the record's unknown initial state, so the residual is taken orthogonal
    to them: the projection of a QR factorisation of the two, by
    Gram-Schmidt in one compiled pass per row
    (:func:`~emdamper.identification._kernels.project_out`), the vectors
    normalised first so that micrometres and metres per second weigh alike.

    Parameters
    ----------
    error : numpy.ndarray
        The residual rows [-], shape ``(sets, K)``.
    first, second : numpy.ndarray
        The free responses [N per unit state], shape ``(sets, K)``; rows
        may be strided views.

    Returns
    -------
    numpy.ndarray
        The projected residual [-], shape ``(sets, K)``.

    """
    from emdamper.identification._kernels import project_out

    out = np.empty(error.shape)
    project_out(error, first, second, out)
    return out


class _TimeProblem(LogProblem):
    """The force residual of the direct route."""

    def __init__(self, records: list[Steady], free: tuple[str, ...], fixed: Mapping[str, float]):
        super().__init__(free, fixed)
        self.records = records
        # The kept samples of a record are its tail (times increase): a
        # slice is a view, where the boolean mask would copy every run.
        self._tails = []
        for r in records:
            start = int(np.argmax(r.keep))
            if not r.keep[start:].all():
                raise AssertionError("a record's kept samples are not its tail")
            self._tails.append((start, r.force[start:] / r.scale))

    def _family(self, thetas: Array) -> Parameters:
        # Shape (sets, 1): each set runs against the three rows of a record.
        columns = {name: np.full((thetas.shape[0], 1), value) for name, value in self.fixed.items()}
        for i, name in enumerate(self.free):
            columns[name] = np.exp(thetas[:, i : i + 1])
        return Parameters(**columns)

    def _errors(self, thetas: Array) -> Array:
        """Residual rows for each parameter set, shape ``(sets, observations)``."""
        family = self._family(thetas)
        parts = []
        for r, (start, target) in zip(self.records, self._tails, strict=True):
            runs = _responses(r, family)[..., start:]
            error = runs[:, 0] / r.scale - target
            parts.append(_without(error, runs[:, 1], runs[:, 2]))
        return np.concatenate(parts, axis=1)

    def residual(self, theta: Array) -> Array:
        return np.asarray(self._errors(np.asarray(theta)[None, :])[0])

    def jacobian(self, theta: Array, *_: Any) -> Array:
        # Central differences for every free parameter, in one batch per record.
        p = len(self.free)
        steps = STEP * np.eye(p)
        rows = self._errors(np.concatenate([theta + steps, theta - steps]))
        return np.asarray((rows[:p] - rows[p:]).T / (2 * STEP))


def _meat(result: Any, records: list[Steady]) -> Array:
    """``Var(J'e)`` of the residual, summed over the records (independent of each other).

    Within a record the residual is not white: noise on the measured motion
    reaches it through the device (``H_v`` times the noise, coloured by the
    device's response), and a sum over correlated samples has a variance
    that ``s^2 J'J`` understates many times over. Its spectrum, smoothed,
    gives the variance for noise of any colour on force and motion alike.
    """
    ends = np.cumsum([int(r.keep.sum()) for r in records])[:-1]
    residuals = np.split(np.asarray(result.fun), ends)
    jacobians = np.split(np.asarray(result.jac), ends)
    return sum(
        (spectral_sandwich(J, e) for J, e in zip(jacobians, residuals, strict=True)),
        start=np.zeros((result.jac.shape[1],) * 2),
    )


@one_blas_thread()  # thin products and the solver's (records, 5) factorisations
def fit_time(
    records: Record | Sequence[Record],
    model: str = "auto",
    fixed: Mapping[str, float] | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    guess: Mapping[str, float] | None = None,
    settle: float | None = None,
    route: str = "auto",
) -> FitResult:
    """Identify the lumped parameters from time records.

    Parameters
    ----------
    records : Record or sequence of Record
        Test-rig records with ``force`` [N], the motion (``velocity`` [m/s]
        or ``displacement`` [m]) and optionally ``actuator_force`` [N];
        fitted jointly. Uniform steps; each record may have its own.
    model : {"auto", "leaky", "rigid"}
        The structure; ``auto`` fits both and keeps the lower AIC.
    fixed : mapping, optional
        Parameters held at given values [SI].
    bounds : mapping, optional
        ``name -> (low, high)`` [SI].
    guess : mapping, optional
        Starting values replacing those of the frequency route [SI].
    settle : float, optional
        Fraction of each record left out [-], in [0, 1). By default 0.5 on
        the frequency route (phasors need the steady state) and 0 on the
        direct route (it solves for the initial state).
    route : {"auto", "direct", "frequency"}
        ``direct`` fits the simulated force to the measured one;
        ``frequency`` fits the phasors of sinusoidal records (better
        conditioned for a classic dynamometer test, and much faster);
        ``auto`` takes ``frequency`` when every record is a sinusoid
        without actuator force and there are at least 3, else ``direct``.

    Returns
    -------
    FitResult
        ``points`` and ``residual_rms`` count samples; the residual is
        relative to each record's RMS force [-].

    Raises
    ------
    InputError
        For a record without force or motion, too short, or without
        coherent excitation; and as :func:`~emdamper.identification.frequency_fit.fit_frequency`.

    """
    raw = as_records(records)
    if route not in ("auto", "direct", "frequency"):
        raise InputError(f"route = {route!r} is not allowed: use auto, direct or frequency")
    if settle is not None:
        settle = check_settle(settle)
    model, fixed, bounds = check_choices(model, fixed, bounds)
    phasor_settle = SETTLE_PHASOR if settle is None else settle
    sine = sinusoidal_records(raw, phasor_settle) if route != "direct" else []
    if route == "frequency" or (route == "auto" and len(sine) == len(raw) >= 3):
        if len(sine) < len(raw):
            odd = next(i for i in range(len(raw)) if i not in sine)
            raise InputError(
                f"record {odd}: the frequency route needs sinusoidal records "
                "without actuator force; use the direct route"
            )
        return fit_frequency(records_to_frequency(raw, phasor_settle), model, fixed, bounds, guess)
    steady = [Steady(r, i, 0.0 if settle is None else settle) for i, r in enumerate(raw)]
    if route == "direct" or phasor_settle != SETTLE_PHASOR:
        sine = sinusoidal_records(raw, SETTLE_PHASOR)
    spectra = start_data(raw, sine)
    band_of = np.concatenate([d.frequency_hz for d in spectra])
    band = (float(band_of.min()), float(band_of.max()))
    structures = ("leaky", "rigid") if model == "auto" else (model,)
    samples = sum(int(r.keep.sum()) for r in steady)
    fits: dict[str, FitResult] = {}
    aic: dict[str, float] = {}
    for structure in structures:
        held = dict(fixed)
        if structure == "rigid":
            held["c_1"] = math.inf
        start = fit_frequency(spectra, structure, fixed, bounds).parameters
        begin = {n: float(getattr(start, n)) for n in NAMES}
        scale = max(begin["c_eq"], math.sqrt(begin["k_m"] * begin["m_eq"]))
        if structure == "leaky" and begin["c_1"] > 1e6 * scale:
            # The start could not see the leakage (c_1 went to its cap):
            # begin the direct fit from a moderate leak instead, so that
            # the search window around the start still holds small c_1.
            begin["c_1"] = 30.0 * scale
        begin.update(dict(guess or {}))
        free = tuple(n for n in NAMES if n not in held)
        problem = _TimeProblem(steady, free, held)
        low, high = log_bounds(free, bounds, begin)
        result = solve(problem, np.log([begin[n] for n in free]), (low, high), max_nfev=200)
        fits[structure] = report(
            result,
            problem,
            samples,
            band,
            structure,
            (low, high),
            samples,
            meat=_meat(result, steady),
            basis=SANDWICH_BASIS,
        )
        aic[structure] = akaike(result.cost, samples, len(free))
    return replace(fits[min(aic, key=aic.__getitem__)], aic=aic)
