"""Input records for simulation: synthetic motions of the free end, and their builders.

Every builder returns a :class:`Record`: uniform sample times [s] and the
free end's speed [m/s] (with its displacement [m] where it is defined
analytically, so no numerical differentiation is involved). Random records
take a seed or a :class:`numpy.random.Generator`; nothing uses NumPy's
global random state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.errors import InputError
from emdamper.parameters import validate_positive

__all__ = [
    "CHANNELS",
    "MAX_SAMPLES",
    "UNIFORM_TOLERANCE",
    "Record",
    "RecordError",
    "band_limited_noise",
    "check_time",
    "multisine",
    "ramp",
    "random_generator",
    "sine",
    "step",
    "sweep",
    "times",
]

Array = NDArray[np.float64]

#: Relative tolerance on the uniformity of the time samples.
UNIFORM_TOLERANCE = 1e-6

#: The most samples a synthetic record may have: a simulation keeps some
#: twenty signals of 8 bytes per sample, so this bounds it near 10 GB.
MAX_SAMPLES = 50_000_000


def random_generator(seed: Any) -> np.random.Generator:
    """The random generator of a seeded function, with the seed checked.

    Parameters
    ----------
    seed : int, None or numpy.random.Generator
        An integer >= 0 (the same numbers every time), None (fresh entropy)
        or a generator, used as it is.

    Returns
    -------
    numpy.random.Generator
        The generator.

    Raises
    ------
    InputError
        For a negative or non-integer seed (numpy would raise a bare
        ``ValueError``).

    """
    if seed is None or isinstance(seed, np.random.Generator):
        return np.random.default_rng(seed)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError(
            f"seed = {seed!r} is not allowed: seed must be an integer >= 0, None or a "
            "numpy Generator"
        )
    return np.random.default_rng(int(seed))


#: The channels a record may carry, with their units.
CHANNELS: dict[str, str] = {
    "velocity": "m/s",
    "displacement": "m",
    "actuator_force": "N",
    "force": "N",
    "current": "A",
    "voltage": "V",
}


class RecordError(InputError):
    """A record that breaks a rule, with where: its channel and, when one is to blame, the sample.

    Attributes
    ----------
    channel : str
        ``"time"`` or a name of :data:`CHANNELS`.
    sample : int or None
        Index of the first offending sample.
    detail : str
        The rule broken, without the channel's name (a file reader prefixes
        its line and column instead).

    """

    def __init__(self, message: str, channel: str, sample: int | None, detail: str) -> None:
        super().__init__(message)
        self.channel, self.sample, self.detail = channel, sample, detail


def check_time(time: ArrayLike, every_step: bool = True) -> float:
    """Validate sample times [s] and return the step [s].

    Parameters
    ----------
    time : array_like
        Sample times [s].
    every_step : bool
        Check every step (one pass over the record). False checks the
        first and the last sample only, for a caller that checks the steps
        in its own pass (the simulation's fused fast path) and calls this
        again to report what it found.

    Returns
    -------
    float
        The mean step ``(t[-1] - t[0]) / (K - 1)`` [s].

    Raises
    ------
    InputError
        Unless there are at least two finite, increasing samples with steps
        equal to within ``UNIFORM_TOLERANCE`` of the step; a
        :class:`RecordError` names the first offending sample.

    """
    from emdamper.simulation._kernels import first_irregular_sample

    t = np.ascontiguousarray(time, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise InputError(f"time must be a 1-D array of at least 2 samples, got shape {t.shape}")
    h = float(t[1] - t[0])
    if np.isfinite(h) and not h > 0:
        raise RecordError(
            f"time must increase: time[1] = {t[1]!r} s follows time[0] = {t[0]!r} s",
            "time",
            1,
            "time must increase",
        )
    if not every_step and np.isfinite(h) and np.isfinite(t[-1]):
        return float((t[-1] - t[0]) / (t.size - 1))
    index = int(first_irregular_sample(t, UNIFORM_TOLERANCE))
    if index < 0:
        return float((t[-1] - t[0]) / (t.size - 1))
    if not np.isfinite(t[index]) or not np.isfinite(h):
        bad = index if not np.isfinite(t[index]) else int(np.flatnonzero(~np.isfinite(t[:2]))[0])
        value = float(t[bad])
        raise RecordError(
            f"time[{bad}] = {value!r} s is not finite", "time", bad, f"{value!r} s is not finite"
        )
    i = index - 1
    late = float(t[index])
    detail = (
        f"{late!r} s does not increase"
        if late <= t[i]
        else f"{late!r} s breaks the uniform step {h!r} s"
    )
    raise RecordError(
        f"time is not uniform: the step from time[{i}] = {float(t[i])!r} s to time[{index}] = "
        f"{late!r} s differs from the first step {h!r} s "
        f"by more than {UNIFORM_TOLERANCE:g} of it",
        "time",
        index,
        detail,
    )


def _channel(name: str, values: ArrayLike, samples: int) -> Array:
    """One channel of a record as a float array, checked against the record's samples."""
    unit = CHANNELS[name]
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise RecordError(
            f"{name} must be numbers [{unit}]", name, None, f"must be numbers [{unit}]"
        ) from None
    if array.ndim != 1:
        detail = f"has shape {array.shape}; time has {samples} samples"
        raise RecordError(f"{name} {detail}", name, None, detail)
    if array.size != samples:
        detail = f"has {array.size} samples; time has {samples}"
        raise RecordError(f"{name} {detail}", name, None, detail)
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        k = int(bad[0])
        value = float(array[k])
        raise RecordError(
            f"{name}[{k}] = {value!r} {unit} is not finite",
            name,
            k,
            f"{value!r} {unit} is not finite",
        )
    return array


@dataclass(frozen=True)
class Record:
    """A sampled motion of the free end, with what was commanded and measured.

    Checked once, on construction, so that every consumer (a simulation, a
    ride run, a fit, a file writer) meets only valid records: the times are
    uniform (:func:`check_time`), the motion is given, and every channel is
    a finite float array with one value per sample. A violation raises a
    :class:`RecordError` that names the channel and the sample.

    Parameters
    ----------
    time : array_like
        Uniform sample times [s], at least 2.
    velocity : array_like or None
        Free-end speed [m/s]; None for a measured displacement record.
    displacement : array_like or None
        Free-end displacement [m], when known. At least one of ``velocity``
        and ``displacement`` is given.
    actuator_force : array_like or None
        Commanded machine force [N], when given.
    force : array_like or None
        Measured force at the free end [N], when given (test-rig records).
    current : array_like or None
        Measured machine current [A], when given.
    voltage : array_like or None
        Measured terminal voltage [V], when given.

    """

    time: Array
    velocity: Array | None
    displacement: Array | None = None
    actuator_force: Array | None = None
    force: Array | None = None
    current: Array | None = None
    voltage: Array | None = None

    def __post_init__(self) -> None:
        time = np.asarray(self.time, dtype=float)
        check_time(time)
        object.__setattr__(self, "time", time)
        if self.velocity is None and self.displacement is None:
            raise RecordError(
                "a record needs the free end's motion: velocity [m/s] or displacement [m]",
                "velocity",
                None,
                "missing, and so is displacement",
            )
        for name in CHANNELS:
            values = getattr(self, name)
            if values is not None:
                object.__setattr__(self, name, _channel(name, values, time.size))

    @property
    def samples(self) -> int:
        """Number of samples ``K``."""
        return int(self.time.size)

    @property
    def step(self) -> float:
        """The time step [s], ``(t[-1] - t[0]) / (K - 1)``."""
        return float((self.time[-1] - self.time[0]) / (self.time.size - 1))


def times(duration: float, dt: float) -> Array:
    """Uniform samples ``0, dt, ..., duration`` (``duration/dt`` rounded to an integer).

    Parameters
    ----------
    duration : float
        Length of the record [s], at least ``dt``.
    dt : float
        The step [s], > 0.

    Returns
    -------
    numpy.ndarray
        The sample times [s].

    Raises
    ------
    InputError
        Unless both are finite and positive with ``duration >= dt``, and
        the samples are at most :data:`MAX_SAMPLES`.

    """
    duration, dt = (
        float(validate_positive("duration", duration, "s")),
        float(validate_positive("dt", dt, "s")),
    )
    if duration < dt:
        raise InputError(
            f"duration = {duration!r} s is not allowed: it must be at least dt = {dt!r} s"
        )
    steps = round(duration / dt)
    if steps + 1 > MAX_SAMPLES:
        raise InputError(
            f"duration / dt = {duration!r} s / {dt!r} s makes {steps + 1:.3g} samples, "
            f"more than the {MAX_SAMPLES:.0e} a record may have: lengthen dt or shorten "
            "the record"
        )
    return np.arange(steps + 1, dtype=np.float64) * dt


def sine(amplitude: float, frequency_hz: float, duration: float, dt: float) -> Record:
    """Displacement ``X sin(2 pi f t)`` of the free end, the device starting at rest.

    Parameters
    ----------
    amplitude : float
        Displacement amplitude ``X`` [m] (half the stroke).
    frequency_hz : float
        Frequency [Hz].
    duration, dt : float
        Length and step of the record [s].

    Returns
    -------
    Record
        The speed [m/s] and the displacement [m], both exact.

    """
    amplitude = float(validate_positive("amplitude", amplitude, "m"))
    omega = 2.0 * math.pi * float(validate_positive("frequency_hz", frequency_hz, "Hz"))
    t = times(duration, dt)
    return Record(t, amplitude * omega * np.cos(omega * t), amplitude * np.sin(omega * t))


def multisine(
    amplitudes: ArrayLike,
    frequencies_hz: ArrayLike,
    duration: float,
    dt: float,
    phases_deg: ArrayLike | None = None,
) -> Record:
    """A sum of displacement sines ``sum X_i sin(2 pi f_i t + phi_i)``.

    Parameters
    ----------
    amplitudes : array_like
        ``X_i`` [m], each > 0.
    frequencies_hz : array_like
        ``f_i`` [Hz], each > 0, as many as amplitudes.
    duration, dt : float
        Length and step of the record [s].
    phases_deg : array_like, optional
        ``phi_i`` [deg]; zero by default.

    Returns
    -------
    Record
        The speed [m/s] and the displacement [m], both exact.

    """
    X = np.atleast_1d(np.asarray(amplitudes, dtype=float))
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    phi = np.radians(
        np.zeros_like(f) if phases_deg is None else np.asarray(phases_deg, dtype=float)
    )
    if not (X.shape == f.shape == phi.shape) or X.ndim != 1:
        raise InputError("multisine needs as many amplitudes, frequencies and phases")
    for i in range(X.size):
        float(validate_positive(f"amplitudes[{i}]", X[i], "m"))
        float(validate_positive(f"frequencies_hz[{i}]", f[i], "Hz"))
    t = times(duration, dt)
    arg = 2.0 * np.pi * f[:, None] * t + phi[:, None]
    omega = 2.0 * np.pi * f[:, None]
    return Record(
        t, np.sum(X[:, None] * omega * np.cos(arg), 0), np.sum(X[:, None] * np.sin(arg), 0)
    )


def sweep(
    amplitude: float,
    f_start_hz: float,
    f_stop_hz: float,
    duration: float,
    dt: float,
    kind: str = "logarithmic",
) -> Record:
    """A displacement sweep ``X sin(phase(t))`` from ``f_start_hz`` to ``f_stop_hz``.

    Parameters
    ----------
    amplitude : float
        Displacement amplitude ``X`` [m].
    f_start_hz, f_stop_hz : float
        The first and last instantaneous frequencies [Hz].
    duration, dt : float
        Length and step of the record [s].
    kind : {"logarithmic", "linear"}
        ``"linear"``: the frequency linear in time; ``"logarithmic"``:
        exponential in time.

    Returns
    -------
    Record
        The speed (the exact derivative) [m/s] and the displacement [m].

    """
    amplitude = float(validate_positive("amplitude", amplitude, "m"))
    f0, f1 = (
        float(validate_positive("f_start_hz", f_start_hz, "Hz")),
        float(validate_positive("f_stop_hz", f_stop_hz, "Hz")),
    )
    t = times(duration, dt)
    T = t[-1]
    if kind == "linear":
        frequency = f0 + (f1 - f0) * t / T
        phase = 2.0 * np.pi * (f0 * t + 0.5 * (f1 - f0) * t**2 / T)
    elif kind == "logarithmic":
        if f0 == f1:
            frequency, phase = np.full_like(t, f0), 2.0 * np.pi * f0 * t
        else:
            rate = math.log(f1 / f0) / T
            frequency = f0 * np.exp(rate * t)
            phase = 2.0 * np.pi * f0 * np.expm1(rate * t) / rate
    else:
        raise InputError(f"kind = {kind!r} is not allowed: kind must be linear or logarithmic")
    omega = 2.0 * np.pi * frequency
    return Record(t, amplitude * omega * np.cos(phase), amplitude * np.sin(phase))


def step(speed: float, start: float, duration: float, dt: float) -> Record:
    """A speed step to ``speed`` at ``start`` (the displacement then ramps).

    Parameters
    ----------
    speed : float
        The speed after the step [m/s].
    start : float
        When it steps [s].
    duration, dt : float
        Length and step of the record [s].

    Returns
    -------
    Record
        The speed [m/s] and the displacement [m].

    """
    t = times(duration, dt)
    v = np.where(t >= start, float(speed), 0.0)
    return Record(t, v, np.maximum(t - start, 0.0) * float(speed))


def ramp(acceleration: float, duration: float, dt: float) -> Record:
    """A speed rising linearly, ``v = a t``.

    Parameters
    ----------
    acceleration : float
        ``a`` [m/s^2].
    duration, dt : float
        Length and step of the record [s].

    Returns
    -------
    Record
        The speed [m/s] and the displacement ``a t^2 / 2`` [m].

    """
    t = times(duration, dt)
    a = float(acceleration)
    return Record(t, a * t, 0.5 * a * t**2)


def band_limited_noise(
    rms: float,
    f_low_hz: float,
    f_high_hz: float,
    duration: float,
    dt: float,
    seed: int | np.random.Generator | None = None,
) -> Record:
    """Gaussian speed noise with a flat spectrum between two frequencies.

    White noise is filtered in the frequency domain (every bin outside
    ``[f_low_hz, f_high_hz]`` set to zero) and scaled to the given RMS.

    Parameters
    ----------
    rms : float
        RMS of the speed [m/s], > 0.
    f_low_hz, f_high_hz : float
        The band [Hz]; ``f_high_hz`` at most the Nyquist frequency.
    duration, dt : float
        Length and step of the record [s].
    seed : int, Generator or None
        Seed of the noise.

    Returns
    -------
    Record
        The speed [m/s] (no displacement).

    Raises
    ------
    InputError
        For bad values, a band above the Nyquist frequency or one that holds
        no frequency of the record.

    """
    rms = float(validate_positive("rms", rms, "m/s"))
    f_low, f_high = (
        float(validate_positive("f_low_hz", f_low_hz, "Hz")),
        float(validate_positive("f_high_hz", f_high_hz, "Hz")),
    )
    if f_high <= f_low:
        raise InputError(f"f_high_hz = {f_high!r} Hz must exceed f_low_hz = {f_low!r} Hz")
    t = times(duration, dt)
    if f_high > 0.5 / dt:
        raise InputError(
            f"f_high_hz = {f_high!r} Hz is above the Nyquist frequency {0.5 / dt!r} Hz"
        )
    rng = random_generator(seed)
    spectrum = np.fft.rfft(rng.standard_normal(t.size))
    f = np.fft.rfftfreq(t.size, dt)
    outside = (f < f_low) | (f > f_high)
    if np.all(outside):
        raise InputError(
            f"the band {f_low!r} to {f_high!r} Hz holds no frequency of a {t[-1]!r} s "
            f"record (resolution {float(f[1])!r} Hz): widen the band or lengthen the record"
        )
    spectrum[outside] = 0.0
    v = np.fft.irfft(spectrum, t.size)
    v *= rms / np.sqrt(np.mean(v**2))
    return Record(t, v)
