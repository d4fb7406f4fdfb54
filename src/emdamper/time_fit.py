"""Identification from time records: the direct route.

The transfer-function route (:func:`emdamper.identification.records_to_frequency`)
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
* **Uncertainty** and **identifiability** as there, with one observation
  per sample; the "measured band" of the resonance check is the band the
  start used (where the records carry coherent excitation).

Noise on the force is what the least squares assumes; noise on the measured
motion is an error in the input, which biases any output-error fit a little
(it acts like extra force noise filtered by the device).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import signal

from emdamper.errors import InputError
from emdamper.identification import (
    NAMES,
    FitResult,
    FrequencyData,
    LogProblem,
    _frequency_of,
    _log_bounds,
    _phasor,
    _report,
    akaike,
    check_choices,
    check_settle,
    fit_frequency,
    noisy,
    records_to_frequency,
    solve,
)
from emdamper.machine import Machine
from emdamper.parameters import Parameters, validate_value
from emdamper.signals import Record
from emdamper.simulation import check_time

__all__ = ["fit_time", "record_spectra", "records_data", "synthesize_record"]

Array = NDArray[np.float64]
#: Bins of the H1 estimate are kept above this (multiple) coherence.
COHERENCE = 0.9
#: Bins where the speed's power is below this share of its peak are not excited.
EXCITED = 1e-4
#: Relative step of the central-difference Jacobian, in log-parameters.
STEP = 1e-5


class _Steady:
    """A record's arrays, checked, with the samples that enter the residual."""

    def __init__(self, record: Record, number: int, settle: float):
        if not isinstance(record, Record):
            raise InputError(f"record {number}: expected a Record, got {type(record).__name__}")
        if record.force is None:
            raise InputError(f"record {number}: a fit needs the measured force (column force [N])")
        self.time = np.asarray(record.time, dtype=float)
        check_time(self.time)
        self.velocity = None if record.velocity is None else np.asarray(record.velocity, float)
        self.displacement = (
            None if record.displacement is None else np.asarray(record.displacement, float)
        )
        if self.velocity is None and self.displacement is None:
            raise InputError(f"record {number}: give its velocity or its displacement")
        self.actuator_force = (
            None
            if record.actuator_force is None or not np.any(record.actuator_force)
            else np.asarray(record.actuator_force, float)
        )
        self.force = np.asarray(record.force, dtype=float)
        t = self.time
        self.keep = t >= t[0] + settle * (t[-1] - t[0])
        if self.keep.sum() < 16:
            raise InputError(f"record {number}: fewer than 16 samples after the settling time")
        self.scale = float(np.sqrt(np.mean(self.force[self.keep] ** 2)))
        if not self.scale > 0:
            raise InputError(f"record {number}: the measured force is zero throughout")
        self.speed = (
            self.velocity if self.velocity is not None else np.gradient(self.displacement, t)  # type: ignore[arg-type]
        )

    def simulate(self, params: Parameters) -> Array:
        """Forced and free responses [N], shape ``params.shape + (3, samples)``.

        Row 0 is the force for the record's inputs from rest; rows 1 and 2
        the free responses to a unit initial ``delta`` [m] and ``v_eq``
        [m/s]. ``params`` is a family of shape ``(N, 1)``.
        """
        from emdamper.simulation import simulate  # the compiled engine, loaded on use

        def with_free_runs(values: Array | None) -> Array | None:
            if values is None:
                return None
            return np.concatenate([values[None, :], np.zeros((2, values.size))])

        run = simulate(
            params,
            self.time,
            velocity=with_free_runs(self.velocity),
            displacement=None if self.velocity is not None else with_free_runs(self.displacement),
            actuator_force=with_free_runs(self.actuator_force),
            initial_state=np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]),
            energy=False,
            outputs=["F"],
        )
        return np.asarray(run.signals["F"])

    def sinusoidal(self) -> bool:
        """At least 2 steady cycles of one sine that explains 99 % of the speed's variance."""
        t, v = self.time[self.keep], self.speed[self.keep]
        frequency = _frequency_of(t, v)
        _, rest = _phasor(t, v, 2 * math.pi * frequency)
        return bool(frequency * (t[-1] - t[0]) >= 2.0 and rest**2 < 0.01 * float(np.var(v)))


def record_spectra(record: Record, settle: float = 0.2) -> FrequencyData:
    """``H_v`` of a broadband record, from its Welch spectra (the ``H1`` estimate).

    Without an actuator force ``H_v = -S_vf / S_vv``; with one, the
    two-input estimate solves ``[S_vf, S_af] = [-H_v, H_a] S_xx`` bin by
    bin (``x = (v, F_a)``), which separates the two paths when the inputs
    are not fully coherent. Segments are a quarter of the record (Welch,
    50 % overlap, Hann window). Bins whose (multiple) coherence is below
    :data:`COHERENCE`, or where the speed's power is below :data:`EXCITED`
    of its peak, are dropped; the standard deviation of a kept bin is
    ``|H| sqrt((1 - g^2) / (2 n g^2))`` for ``n`` averaged segments.

    Parameters
    ----------
    record : Record
        With ``force`` [N] and its motion.
    settle : float
        Fraction of the record discarded as the transient [-].

    Returns
    -------
    FrequencyData
        ``H_v`` [N s/m] at the kept bins [Hz].

    Raises
    ------
    InputError
        When fewer than 3 bins are coherent.

    """
    steady = _Steady(record, 0, settle)
    keep = steady.keep
    t = steady.time[keep]
    fs = 1.0 / float(t[1] - t[0])
    # Long segments (about seven averages): a segment much longer than the
    # device's memory keeps the leakage of each segment's transient small.
    segment = min(t.size, 2 ** int(math.log2(max(t.size // 4, 64))))
    segments = max(1, 2 * t.size // segment - 1)  # Welch's 50 % overlap
    inputs = [steady.speed[keep]]
    if steady.actuator_force is not None:
        inputs.append(steady.actuator_force[keep])
    force = steady.force[keep]

    def cross(a: Array, b: Array) -> tuple[Array, NDArray[np.complex128]]:
        f, s = signal.csd(a, b, fs=fs, nperseg=segment)
        return f, s

    f, _ = cross(inputs[0], inputs[0])
    m = len(inputs)
    S_xx = np.empty((f.size, m, m), dtype=complex)
    S_xf = np.empty((f.size, m), dtype=complex)
    for i in range(m):
        S_xf[:, i] = cross(inputs[i], force)[1]
        for j in range(m):
            S_xx[:, i, j] = cross(inputs[i], inputs[j])[1]
    S_ff = cross(force, force)[1].real
    usable = (f > 0) & (np.abs(np.linalg.det(S_xx)) > 0) & (S_ff > 0)
    H = np.zeros((f.size, m), dtype=complex)
    H[usable] = np.linalg.solve(S_xx[usable], S_xf[usable][..., None])[..., 0]
    # Multiple coherence: the share of the force's power the inputs explain.
    explained = np.real(np.einsum("ki,ki->k", np.conj(H), S_xf))
    coherence = np.where(usable, explained / np.where(usable, S_ff, 1.0), 0.0)
    # Only where the motion excites (out-of-band bins hold leakage only).
    excited = S_xx[:, 0, 0].real > EXCITED * np.max(S_xx[:, 0, 0].real)
    good = usable & excited & (coherence > COHERENCE) & (coherence <= 1.0 + 1e-9)
    if good.sum() < 3:
        raise InputError(
            f"the record's force is coherent with its motion (coherence > {COHERENCE}) "
            f"in {int(good.sum())} frequency bins; at least 3 are needed"
        )
    g2 = np.minimum(coherence[good], 1.0 - 1e-12)
    # S_xf holds E[conj(x) f]: F = -H_v V + H_a F_a, so H[:, 0] = -H_v.
    response = -H[good, 0]
    sigma = np.abs(response) * np.sqrt((1.0 - g2) / (2.0 * segments * g2))
    return FrequencyData(
        f[good], response, "H_v", sigma=np.maximum(sigma, 1e-12 * np.abs(response))
    )


class _TimeProblem(LogProblem):
    """The force residual of the direct route."""

    def __init__(self, records: list[_Steady], free: tuple[str, ...], fixed: Mapping[str, float]):
        super().__init__(free, fixed)
        self.records = records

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
        for r in self.records:
            runs = r.simulate(family)[..., r.keep]
            error = (runs[:, 0] - r.force[r.keep]) / r.scale
            # Project out the free responses (the unknown initial state),
            # columns normalised so that micrometres and metres per second
            # weigh alike.
            free = np.swapaxes(runs[:, 1:], -1, -2)
            free = free / np.maximum(np.linalg.norm(free, axis=-2, keepdims=True), 1e-300)
            Q, _ = np.linalg.qr(free)
            error = error - np.einsum("nki,ni->nk", Q, np.einsum("nki,nk->ni", Q, error))
            parts.append(error)
        return np.concatenate(parts, axis=1)

    def residual(self, theta: Array) -> Array:
        return np.asarray(self._errors(np.asarray(theta)[None, :])[0])

    def jacobian(self, theta: Array, *_: Any) -> Array:
        # Central differences for every free parameter, in one batch per record.
        p = len(self.free)
        steps = STEP * np.eye(p)
        rows = self._errors(np.concatenate([theta + steps, theta - steps]))
        return np.asarray((rows[:p] - rows[p:]).T / (2 * STEP))


#: Fraction of a record the start's estimates leave out: phasors need the
#: steady state; the Welch estimate only loses a little to a transient.
SETTLE_PHASOR, SETTLE_SPECTRA = 0.5, 0.2


def _sinusoidal(raw: Sequence[Record], settle: float) -> list[int]:
    """Indices of the sinusoidal records without actuator force."""
    steady = [_Steady(r, i, settle) for i, r in enumerate(raw)]
    return [i for i, r in enumerate(steady) if r.actuator_force is None and r.sinusoidal()]


def records_data(records: Record | Sequence[Record]) -> list[FrequencyData]:
    """``H_v`` estimated from records: what the direct route starts from (and plots).

    Sinusoidal records without actuator force give one phasor each
    (:func:`~emdamper.identification.records_to_frequency`, on the last
    half of each record), the others their coherent Welch bins
    (:func:`record_spectra`, on the last 80 %).
    """
    raw = _records(records)
    return _start_data(raw, _sinusoidal(raw, SETTLE_PHASOR))


def _start_data(raw: Sequence[Record], sine: list[int]) -> list[FrequencyData]:
    if not (len(sine) >= 3 or len(sine) == len(raw)):
        sine = []  # too few phasors to help: every record gives its spectra
    items = [records_to_frequency([raw[i] for i in sine], SETTLE_PHASOR)] if sine else []
    return items + [record_spectra(r, SETTLE_SPECTRA) for i, r in enumerate(raw) if i not in sine]


def _records(records: Record | Sequence[Record]) -> list[Record]:
    raw = [records] if isinstance(records, Record) else list(records)
    if not raw:
        raise InputError("give at least one record")
    return raw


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
        coherent excitation; and as :func:`~emdamper.identification.fit_frequency`.

    """
    raw = _records(records)
    if route not in ("auto", "direct", "frequency"):
        raise InputError(f"route = {route!r} is not allowed: use auto, direct or frequency")
    if settle is not None:
        settle = check_settle(settle)
    model, fixed, bounds = check_choices(model, fixed, bounds)
    phasor_settle = SETTLE_PHASOR if settle is None else settle
    sine = _sinusoidal(raw, phasor_settle) if route != "direct" else []
    if route == "frequency" or (route == "auto" and len(sine) == len(raw) >= 3):
        if len(sine) < len(raw):
            odd = next(i for i in range(len(raw)) if i not in sine)
            raise InputError(
                f"record {odd}: the frequency route needs sinusoidal records "
                "without actuator force; use the direct route"
            )
        return fit_frequency(records_to_frequency(raw, phasor_settle), model, fixed, bounds, guess)
    steady = [_Steady(r, i, 0.0 if settle is None else settle) for i, r in enumerate(raw)]
    if route == "direct" or phasor_settle != SETTLE_PHASOR:
        sine = _sinusoidal(raw, SETTLE_PHASOR)
    spectra = _start_data(raw, sine)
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
        low, high = _log_bounds(free, bounds, begin)
        result = solve(problem, np.log([begin[n] for n in free]), (low, high), max_nfev=200)
        fits[structure] = _report(result, problem, samples, band, structure, (low, high), samples)
        aic[structure] = akaike(result.cost, samples, len(free))
    return replace(fits[min(aic, key=aic.__getitem__)], aic=aic)


def synthesize_record(
    params: Parameters,
    motion: Record,
    noise: float = 0.0,
    seed: int | np.random.Generator | None = None,
    machine: Machine | None = None,
    mode: str = "ideal",
    R_ext: float | None = None,
) -> Record:
    """A test-rig record of a device driven by any motion, with seeded noise.

    The device starts at rest; its force is simulated for the motion (and
    the motion's ``actuator_force``, when it has one), and Gaussian noise of
    RMS ``noise`` relative to each signal's RMS is added to the measured
    motion and force (not to the actuator force, a command known exactly).
    With a machine, its current and terminal voltage are measured too.

    Parameters
    ----------
    params : Parameters
        The device (one, not a family).
    motion : Record
        The free end's ``velocity`` [m/s] or ``displacement`` [m], e.g.
        from :func:`emdamper.signals.band_limited_noise` or
        :func:`emdamper.signals.sweep`; its ``actuator_force`` [N] is the
        force command.
    noise : float
        Relative RMS noise [-].
    seed : int, Generator or None
        Seed of the noise.
    machine : Machine, optional
        The machine, for ``mode="current"`` or ``"shunt"``.
    mode : {"ideal", "current", "shunt"}
        As in :func:`emdamper.simulation.simulate`.
    R_ext : float, optional
        Shunt resistance [ohm].

    Returns
    -------
    Record
        The motion as given (noisy) with ``force`` [N], and with a machine
        ``current`` [A] and ``voltage`` [V].

    """
    from emdamper.simulation import simulate  # the compiled engine, loaded on use

    noise = float(validate_value("noise", noise, "-", "finite and >= 0"))
    if params.shape != ():
        raise InputError("synthesize_record takes one device, not a family")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    run = simulate(
        params,
        motion.time,
        velocity=motion.velocity,
        displacement=None if motion.velocity is not None else motion.displacement,
        actuator_force=motion.actuator_force,
        machine=machine,
        mode=mode,
        R_ext=R_ext,
        energy=False,
        outputs=None if machine is not None else ["F"],
    )
    electrical = ("current", "voltage") if machine is not None else ()
    return Record(
        np.asarray(motion.time, dtype=float),
        noisy(motion.velocity, noise, rng),
        noisy(motion.displacement, noise, rng),
        None if motion.actuator_force is None else np.asarray(motion.actuator_force, float),
        *(noisy(run.signals[name], noise, rng) for name in ("F", *electrical)),
    )
