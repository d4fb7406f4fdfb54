"""From test-rig records to frequency-response data: sine-fit phasors and Welch spectra.

Two estimates of ``H_v`` from records of the free end's motion and the
measured force:

* :func:`records_to_frequency` — one phasor per sinusoidal record (a
  classic dynamometer test): the frequency is estimated from the record, the
  steady part is fitted with a sine by least squares, and the fit's
  residuals give the point's standard deviation;
* :func:`record_spectra` — the ``H1`` estimate of a broadband record from
  its Welch spectra, kept where the (multiple) coherence is high.

:func:`records_data` picks the right one for each record; it is what the
direct route of :mod:`~emdamper.identification.time_fit` starts from.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.identification.fitting import check_settle
from emdamper.identification.frequency_fit import FrequencyData
from emdamper.simulation.signals import Record

__all__ = [
    "COHERENCE",
    "EXCITED",
    "SETTLE_PHASOR",
    "SETTLE_SPECTRA",
    "Steady",
    "as_records",
    "frequency_of",
    "phasor",
    "record_spectra",
    "records_data",
    "records_to_frequency",
    "sinusoidal_records",
    "start_data",
]

Array = NDArray[np.float64]
#: Bins of the H1 estimate are kept above this (multiple) coherence.
COHERENCE = 0.9
#: Bins where the speed's power is below this share of its peak are not excited.
EXCITED = 1e-4


class Steady:
    """A record's arrays with the samples that enter a fit, and its force scale.

    The record checked itself (:class:`~emdamper.simulation.signals.Record`);
    what a fit needs beyond that is checked here: the measured force, enough
    samples after ``settle``, and a force that is not zero throughout.

    Parameters
    ----------
    record : Record
        A test-rig record with ``force`` [N].
    number : int
        Its position among the records, for messages.
    settle : float
        Fraction of the record left out at its start [-].

    """

    def __init__(self, record: Record, number: int, settle: float):
        if not isinstance(record, Record):
            raise InputError(f"record {number}: expected a Record, got {type(record).__name__}")
        if record.force is None:
            raise InputError(f"record {number}: a fit needs the measured force (column force [N])")
        self.time = record.time
        self.velocity, self.displacement = record.velocity, record.displacement
        # An all-zero command is no command: the record is fitted as F_a = 0.
        given = record.actuator_force
        self.actuator_force = None if given is None or not np.any(given) else given
        self.force = record.force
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

    def sinusoidal(self) -> bool:
        """Whether the record is a sine test.

        Returns
        -------
        bool
            At least 2 steady cycles of one sine that explains 99 % of the speed's
            variance.

        """
        t, v = self.time[self.keep], self.speed[self.keep]
        frequency = frequency_of(t, v)
        _, rest = phasor(t, v, 2 * math.pi * frequency)
        return bool(frequency * (t[-1] - t[0]) >= 2.0 and rest**2 < 0.01 * float(np.var(v)))


def phasor(t: Array, values: Array, omega: float) -> tuple[complex, float]:
    """Least-squares ``a + Re(X e^{j omega t})`` of a record, and the residual RMS.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    values : numpy.ndarray
        The signal at those times [its unit].
    omega : float
        The angular frequency [rad/s].

    Returns
    -------
    phasor : complex
        ``X`` [the signal's unit].
    residual : float
        RMS of what the sine does not explain [the signal's unit].

    """
    basis = np.column_stack([np.ones_like(t), np.cos(omega * t), -np.sin(omega * t)])
    coefficients, *_ = np.linalg.lstsq(basis, values, rcond=None)
    residual = values - basis @ coefficients
    return complex(coefficients[1], coefficients[2]), float(np.sqrt(np.mean(residual**2)))


def frequency_of(t: Array, speed: Array) -> float:
    """The dominant frequency of a record: the periodogram's peak, refined.

    The refinement minimises the sine fit's residual over a bin either side
    (a bounded scalar search), so records need not hold whole cycles. (The
    fitted amplitude is not the criterion: off the true frequency it can
    grow while the fit worsens.)

    Parameters
    ----------
    t : numpy.ndarray
        Uniform sample times [s].
    speed : numpy.ndarray
        The speed at those times [m/s].

    Returns
    -------
    float
        The frequency [Hz].

    """
    dt = float(t[1] - t[0])
    spectrum = np.abs(np.fft.rfft(speed - speed.mean()))
    f = np.fft.rfftfreq(t.size, dt)
    k = int(np.argmax(spectrum[1:]) + 1)
    width = f[1]
    from scipy import optimize  # slow to import: kept out of start-up

    result = optimize.minimize_scalar(
        lambda x: phasor(t, speed, 2 * math.pi * x)[1],
        bounds=(max(f[k] - width, width / 2), f[k] + width),
        method="bounded",
        options={"xatol": 1e-10 * f[k]},
    )
    return float(result.x)


def records_to_frequency(records: Sequence[Record], settle: float = 0.5) -> FrequencyData:
    """The transfer-function route: ``H_v`` at each sinusoidal record's frequency.

    Each record (a :class:`~emdamper.simulation.signals.Record` with ``force``, and no
    actuator force: ``F_a = 0``) is a sinusoidal test at one frequency. On
    its last ``1 - settle`` of the samples (the steady state), a least-squares
    sine fit gives the phasors of the speed ``V`` and of the force ``F``, so
    ``H_v = -F/V``; the fit's residuals give the point's standard deviation,
    ``|H| (2/sqrt(N)) sqrt((s_F/|F|)^2 + (s_V/|V|)^2)``: over ``N`` samples each
    quadrature of a fitted phasor has the variance ``2 s^2 / N`` for noise
    of RMS ``s``, so the phasor's complex error has ``E|dX|^2 = 4 s^2 / N``,
    and the relative errors of ``F`` and ``V`` add in ``H = -F/V``.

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
        frequency = frequency_of(t[keep], speed[keep])
        cycles = frequency * (t[keep][-1] - t[keep][0])
        if cycles < 2.0:
            raise InputError(
                f"record {number}: its steady part holds {cycles:.3g} cycles of "
                f"{frequency:.4g} Hz; a sine fit needs at least 2"
            )
        omega = 2 * math.pi * frequency
        V, s_v = phasor(t[keep], speed[keep], omega)
        F, s_f = phasor(t[keep], np.asarray(record.force, dtype=float)[keep], omega)
        H = -F / V
        n = int(keep.sum())
        sigma = abs(H) * (2.0 / math.sqrt(n)) * math.hypot(s_f / abs(F), s_v / abs(V))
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


def record_spectra(record: Record, settle: float = 0.2) -> FrequencyData:
    """``H_v`` of a broadband record, from its Welch spectra (the ``H1`` estimate).

    Without an actuator force ``H_v = -S_vf / S_vv``; with one, the
    two-input estimate solves ``[S_vf, S_af] = [-H_v, H_a] S_xx`` bin by
    bin (``x = (v, F_a)``), which separates the two paths when the inputs
    are not fully coherent. Segments are a quarter of the record (Welch,
    50 % overlap, Hann window). Bins whose (multiple) coherence is below
    :data:`COHERENCE`, or where the speed's power is below :data:`EXCITED`
    of its peak, are dropped; the standard deviation of a kept bin is
    ``|H| sqrt((1 - g^2) / (n g^2))`` for ``n`` averaged segments (the
    magnitude's and the phase's random errors together). It does not count
    the leakage of a record's start from rest into its first segments.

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
    steady = Steady(record, 0, settle)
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

    from scipy import signal  # slow to import: kept out of start-up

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
    # The magnitude's and the phase's normalised errors are each
    # sqrt((1 - g^2) / (2 n g^2)) (Bendat and Piersol); the complex error adds both.
    sigma = np.abs(response) * np.sqrt((1.0 - g2) / (segments * g2))
    return FrequencyData(
        f[good], response, "H_v", sigma=np.maximum(sigma, 1e-12 * np.abs(response))
    )


#: Fraction of a record the start's estimates leave out: phasors need the
#: steady state; the Welch estimate only loses a little to a transient.
SETTLE_PHASOR, SETTLE_SPECTRA = 0.5, 0.2


def sinusoidal_records(raw: Sequence[Record], settle: float) -> list[int]:
    """Indices of the sinusoidal records without actuator force.

    Parameters
    ----------
    raw : sequence of Record
        Test-rig records with ``force`` [N].
    settle : float
        Fraction of each record left out at its start [-].

    Returns
    -------
    list of int
        The positions of the records that are sine tests (:meth:`Steady.sinusoidal`).

    """
    steady = [Steady(r, i, settle) for i, r in enumerate(raw)]
    return [i for i, r in enumerate(steady) if r.actuator_force is None and r.sinusoidal()]


def records_data(records: Record | Sequence[Record]) -> list[FrequencyData]:
    """``H_v`` estimated from records: what the direct route starts from (and plots).

    Sinusoidal records without actuator force give one phasor each
    (:func:`records_to_frequency`, on the last half of each record), the
    others their coherent Welch bins (:func:`record_spectra`, on the last
    80 %).

    Parameters
    ----------
    records : Record or sequence of Record
        Test-rig records with ``force`` [N].

    Returns
    -------
    list of FrequencyData
        ``H_v`` [N s/m] with each point's standard deviation.

    """
    raw = as_records(records)
    return start_data(raw, sinusoidal_records(raw, SETTLE_PHASOR))


def start_data(raw: Sequence[Record], sine: list[int]) -> list[FrequencyData]:
    """``H_v`` of records: phasors of the sinusoidal ones (if at least 3, or all), spectra else.

    Parameters
    ----------
    raw : sequence of Record
        The records, with ``force`` [N].
    sine : list of int
        Indices of the sinusoidal records without actuator force.

    Returns
    -------
    list of FrequencyData
        ``H_v`` [N s/m]: one set of phasors, then one set per other record.

    """
    if not (len(sine) >= 3 or len(sine) == len(raw)):
        sine = []  # too few phasors to help: every record gives its spectra
    items = [records_to_frequency([raw[i] for i in sine], SETTLE_PHASOR)] if sine else []
    return items + [record_spectra(r, SETTLE_SPECTRA) for i, r in enumerate(raw) if i not in sine]


def as_records(records: Record | Sequence[Record]) -> list[Record]:
    """One record or several, as a non-empty list.

    Parameters
    ----------
    records : Record or sequence of Record
        What a fit was given.

    Returns
    -------
    list of Record
        The records.

    Raises
    ------
    InputError
        When there is none.

    """
    raw = [records] if isinstance(records, Record) else list(records)
    if not raw:
        raise InputError("give at least one record")
    return raw
