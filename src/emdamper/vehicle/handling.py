"""Handling manoeuvres: the lateral and longitudinal accelerations a car is driven through.

A full car rolls and pitches under the inertial moments of its body's
acceleration: a lateral acceleration ``a_y`` [m/s^2] acting at the centre
of gravity's height above the roll axis gives a roll moment, a
longitudinal one ``a_x`` a pitch moment. These functions give the
histories of the standard manoeuvres, smooth enough to be driven with a
first-order hold (each is continuous, its slope bounded):

* :func:`steady_cornering` — a ramp to a constant lateral acceleration, held
  (ISO 4138);
* :func:`step_steer` — a lateral acceleration that rises in a given time
  from zero to its final value (ISO 7401's step input, seen at the body);
* :func:`sine_with_dwell` — the lateral acceleration of the sine-with-dwell
  test (FMVSS 126, after NHTSA's procedure: a 0.7 Hz sine whose second
  peak is held for 500 ms), taken as the steering's shape at the body;
* :func:`braking` — a deceleration that builds up with a bounded jerk, held,
  and released (or an acceleration, with a negative value).

:func:`combined` puts a lateral history and a longitudinal one together
(braking in a turn). The ramps are half-cosines: their slope is zero at
both ends. :class:`Handling` says how the accelerations enter a car's loop
(built by :func:`emdamper.vehicle.full_ride.build_full_ride`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.parameters import validate_positive, validate_value
from emdamper.simulation.signals import times

__all__ = [
    "Handling",
    "Manoeuvre",
    "braking",
    "combined",
    "sine_with_dwell",
    "steady_cornering",
    "step_steer",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Handling:
    """How the body's lateral and longitudinal accelerations enter the loop (a full car).

    ``x' = A x + B_road w + B a`` for ``a = (a_y, a_x)`` [m/s^2], the
    lateral (to the left) and longitudinal (forward) accelerations of the
    body's centre of gravity, and each output gains ``outputs[name] . a``.

    Attributes
    ----------
    B : numpy.ndarray
        ``(n, 2)`` [state derivative per m/s^2].
    outputs : dict of str to numpy.ndarray
        Output name -> its direct term in ``a``, ``(2,)``.

    """

    B: Array
    outputs: dict[str, Array]


@dataclass(frozen=True)
class Manoeuvre:
    """The accelerations of a manoeuvre at the body's centre of gravity.

    Attributes
    ----------
    time : numpy.ndarray
        Uniform sample times [s], from 0.
    lateral : numpy.ndarray
        Lateral acceleration ``a_y`` [m/s^2], positive to the left (a left
        turn).
    longitudinal : numpy.ndarray
        Longitudinal acceleration ``a_x`` [m/s^2], positive forward (braking
        is negative).
    name : str
        For tables and legends.

    """

    time: Array
    lateral: Array
    longitudinal: Array
    name: str = ""

    def __post_init__(self) -> None:
        if not (self.time.shape == self.lateral.shape == self.longitudinal.shape):
            raise InputError("a manoeuvre's time, lateral and longitudinal records differ in size")


def _ramp(t: Array, start: float, length: float) -> Array:
    """0 before ``start``, 1 after ``start + length``, a half-cosine between."""
    if length == 0.0:
        return np.asarray(t >= start, dtype=float)
    x = np.clip((t - start) / length, 0.0, 1.0)
    return np.asarray(0.5 - 0.5 * np.cos(math.pi * x), dtype=np.float64)


def _level(name: str, value: float, unit: str = "m/s^2") -> float:
    return float(validate_value(name, value, unit, "a finite number", -math.inf, True))


def _time(name: str, value: float) -> float:
    return float(validate_value(name, value, "s", "finite and >= 0", 0.0, True))


def _lateral_ramp(
    lateral: float,
    duration: float,
    dt: float,
    start: float,
    length: tuple[str, float],
    name: str,
) -> Manoeuvre:
    """A lateral acceleration ramped from 0 to ``lateral`` and held."""
    t = times(duration, dt)
    ramp = _ramp(t, _time("start", start), _time(*length))
    a_y = _level("lateral", lateral) * ramp
    return Manoeuvre(t, a_y, np.zeros_like(t), f"{name} {lateral:g} m/s^2")


def steady_cornering(
    lateral: float, duration: float, dt: float, ramp: float = 1.0, start: float = 0.5
) -> Manoeuvre:
    """A ramp to a steady lateral acceleration, held to the end.

    Parameters
    ----------
    lateral : float
        The steady lateral acceleration [m/s^2] (positive: a left turn).
    duration, dt : float
        Length and step of the record [s].
    ramp : float
        How long the acceleration takes to build up [s], >= 0.
    start : float
        When it starts to build up [s], >= 0.

    Returns
    -------
    Manoeuvre
        The lateral history; no longitudinal acceleration.

    """
    return _lateral_ramp(lateral, duration, dt, start, ("ramp", ramp), "steady cornering")


def step_steer(
    lateral: float, duration: float, dt: float, rise: float = 0.2, start: float = 1.0
) -> Manoeuvre:
    """A step of lateral acceleration with a given rise time (ISO 7401).

    Parameters
    ----------
    lateral : float
        The final lateral acceleration [m/s^2].
    duration, dt : float
        Length and step of the record [s].
    rise : float
        The rise time from 0 to ``lateral`` [s], >= 0 (0.15 to 0.25 s at the
        steering wheel in ISO 7401).
    start : float
        When the step starts [s].

    Returns
    -------
    Manoeuvre
        The lateral history; no longitudinal acceleration.

    """
    return _lateral_ramp(lateral, duration, dt, start, ("rise", rise), "step steer")


def sine_with_dwell(
    peak: float,
    dt: float,
    frequency: float = 0.7,
    dwell: float = 0.5,
    start: float = 1.0,
    settle: float = 3.0,
) -> Manoeuvre:
    """The sine-with-dwell lateral acceleration (FMVSS 126).

    ``a_y = peak sin(2 pi f (t - start))`` for three quarters of a cycle, held
    at ``-peak`` (the second peak) for ``dwell``, then the last quarter cycle
    back to zero, and zero for ``settle``.

    Parameters
    ----------
    peak : float
        The sine's amplitude [m/s^2] (its first peak's sign: positive, a
        left turn first).
    dt : float
        The step [s].
    frequency : float
        The sine's frequency [Hz], > 0 (0.7 Hz in the procedure).
    dwell : float
        How long the second peak is held [s], >= 0 (0.5 s).
    start : float
        When the sine starts [s].
    settle : float
        How long the record runs after the sine ends [s].

    Returns
    -------
    Manoeuvre
        The lateral history; no longitudinal acceleration.

    """
    f = float(validate_positive("frequency", frequency, "Hz"))
    A = _level("peak", peak)
    t0, hold = _time("start", start), _time("dwell", dwell)
    period = 1.0 / f
    end = t0 + period + hold
    t = times(end + _time("settle", settle), dt)
    a_y = np.zeros_like(t)
    first = (t >= t0) & (t < t0 + 0.75 * period)
    a_y[first] = A * np.sin(2 * math.pi * f * (t[first] - t0))
    held = (t >= t0 + 0.75 * period) & (t < t0 + 0.75 * period + hold)
    a_y[held] = -A
    last = (t >= t0 + 0.75 * period + hold) & (t < end)
    a_y[last] = A * np.sin(2 * math.pi * f * (t[last] - t0 - hold))
    return Manoeuvre(t, a_y, np.zeros_like(t), f"sine with dwell {peak:g} m/s^2")


def braking(
    deceleration: float,
    duration: float,
    dt: float,
    build: float = 0.3,
    start: float = 0.5,
    hold: float | None = None,
) -> Manoeuvre:
    """A braking manoeuvre: the deceleration builds up, is held, and is released.

    Parameters
    ----------
    deceleration : float
        The held deceleration [m/s^2] (positive: braking; negative: an
        acceleration).
    duration, dt : float
        Length and step of the record [s].
    build : float
        How long it takes to build up, and to release [s], >= 0.
    start : float
        When braking starts [s].
    hold : float, optional
        How long it is held [s]; to the end of the record by default.

    Returns
    -------
    Manoeuvre
        The longitudinal history (``-deceleration`` while held); no lateral
        acceleration.

    """
    t = times(duration, dt)
    level = _level("deceleration", deceleration)
    t0, ramp = _time("start", start), _time("build", build)
    profile = _ramp(t, t0, ramp)
    if hold is not None:
        profile = profile - _ramp(t, t0 + ramp + _time("hold", hold), ramp)
    return Manoeuvre(t, np.zeros_like(t), -level * profile, f"braking {deceleration:g} m/s^2")


def combined(lateral: Manoeuvre, longitudinal: Manoeuvre) -> Manoeuvre:
    """A lateral manoeuvre and a longitudinal one at once (braking in a turn).

    Parameters
    ----------
    lateral : Manoeuvre
        Gives the lateral history.
    longitudinal : Manoeuvre
        Gives the longitudinal history (the same time samples).

    Returns
    -------
    Manoeuvre
        Both histories on the shared time axis.

    Raises
    ------
    InputError
        When the two are not sampled at the same times.

    """
    if lateral.time.shape != longitudinal.time.shape or not np.array_equal(
        lateral.time, longitudinal.time
    ):
        raise InputError(
            "the two manoeuvres must share their time samples (the same duration and step)"
        )
    return Manoeuvre(
        lateral.time,
        lateral.lateral,
        longitudinal.longitudinal,
        f"{lateral.name} with {longitudinal.name}",
    )
