"""Road inputs: ISO 8608 random profiles and deterministic events.

ISO 8608 describes a road by the one-sided PSD of its vertical displacement
against spatial frequency, ``G_d(n) = G_d(n0) (n / n0)^-w``, with
``n0 = 0.1`` cycles/m and ``w = 2`` (any ``w`` is allowed here). The classes
A to H have ``G_d(n0)`` at geometric means ``16e-6 * 4^k`` m^3 (A: 16e-6,
B: 64e-6, C: 256e-6 ... H: 262144e-6), each class spanning a factor 2 either
side (A starts at 0).

Two conventions, both one-sided:

* spatial frequency ``n`` [cycles/m]: ``G_d(n)`` [m^3], reference ``n0 = 0.1``;
* angular spatial frequency ``Omega = 2 pi n`` [rad/m]: ``G_d(Omega) =
  G_d(n) / (2 pi)`` [m^3/rad], reference ``Omega0 = 1 rad/m``, so that class
  A has ``G_d(Omega0) = 1e-6`` m^3 for ``w = 2``.

At a speed ``V`` [m/s] the temporal frequency is ``f = n V``: the
displacement PSD is ``G_z(f) = G_d(f/V) / V`` [m^2/Hz] and the road-speed
PSD ``(2 pi f)^2 G_z(f)``, which for ``w = 2`` is the constant
``4 pi^2 G_d(n0) n0^2 V``: white, so stationary responses follow from a
Lyapunov equation.

Two parallel tracks (a full car's left and right wheels) share the road's
PSD and are correlated by a coherence that falls with spatial frequency
times their distance (:func:`track_coherence`, :func:`random_tracks`).

Deterministic events: :func:`bump`, :func:`pothole`, :func:`road_step`; a sine
sweep of the road is :func:`emdamper.simulation.signals.sweep` (a displacement sweep of
constant amplitude, whose record serves as a road as it stands).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.errors import InputError
from emdamper.parameters import validate_positive, validate_value
from emdamper.simulation.signals import Record, random_generator, times

__all__ = [
    "CLASSES",
    "COHERENCES",
    "N0",
    "OMEGA0",
    "bump",
    "class_roughness",
    "displacement_psd",
    "displacement_psd_angular",
    "pothole",
    "random_road",
    "random_tracks",
    "road_step",
    "temporal_psd",
    "track_coherence",
    "velocity_psd",
]

Array = NDArray[np.float64]
#: The ISO 8608 road classes, smoothest first.
CLASSES = "ABCDEFGH"
_CLASS_LETTERS = frozenset(CLASSES)
#: The reference spatial frequency of ISO 8608 [cycles/m].
N0 = 0.1
#: The reference angular spatial frequency of ISO 8608 [rad/m].
OMEGA0 = 1.0


def class_roughness(road_class: str) -> tuple[float, float, float]:
    """``G_d(n0)`` of an ISO 8608 class.

    Parameters
    ----------
    road_class : str
        ``"A"`` to ``"H"`` (any case).

    Returns
    -------
    lower, mean, upper : float
        The class's bounds and geometric mean of ``G_d(n0)`` [m^3].

    Raises
    ------
    InputError
        For another letter.

    Examples
    --------
    >>> class_roughness("C")
    (0.000128, 0.000256, 0.000512)

    """
    key = road_class.strip().upper() if isinstance(road_class, str) else road_class
    if key not in _CLASS_LETTERS:  # letters, not substrings: "" and "AB" are refused
        raise InputError(f"road class {road_class!r} is not one of {', '.join(CLASSES)}")
    mean = 16e-6 * 4 ** (ord(key) - ord("A"))
    return (0.0 if key == "A" else mean / 2, mean, mean * 2)


def _roughness(road: str | float) -> float:
    if isinstance(road, str):
        return class_roughness(road)[1]
    return float(validate_positive("G_d(n0)", road, "m^3"))


def _waviness(w: float) -> float:
    return float(validate_positive("w", w, "-"))


def displacement_psd(n: ArrayLike, road: str | float, w: float = 2.0) -> Array:
    """``G_d(n) = G_d(n0) (n/n0)^-w`` at spatial frequencies ``n``.

    Parameters
    ----------
    n : array_like
        Spatial frequencies [cycles/m].
    road : str or float
        An ISO 8608 class letter (its geometric mean) or ``G_d(n0)`` [m^3].
    w : float
        Waviness [-], > 0 (ISO 8608: 2).

    Returns
    -------
    numpy.ndarray
        ``G_d(n)`` [m^3].

    """
    return np.asarray(_roughness(road) * (np.divide(n, N0)) ** -_waviness(w))


def displacement_psd_angular(omega: ArrayLike, road: str | float, w: float = 2.0) -> Array:
    """``G_d(Omega)`` at angular spatial frequencies ``Omega``.

    ``G_d(Omega) = G_d(n = Omega / 2 pi) / (2 pi)``, i.e.
    ``G_d(Omega0) (Omega/Omega0)^-w`` with
    ``G_d(Omega0) = G_d(n0) (2 pi n0 / Omega0)^w / (2 pi)``.

    Parameters
    ----------
    omega : array_like
        Angular spatial frequencies [rad/m].
    road : str or float
        An ISO 8608 class letter (its geometric mean) or ``G_d(n0)`` [m^3].
    w : float
        Waviness [-], > 0 (ISO 8608: 2).

    Returns
    -------
    numpy.ndarray
        ``G_d(Omega)`` [m^3/rad].

    """
    return displacement_psd(np.divide(omega, 2 * math.pi), road, w) / (2 * math.pi)


def temporal_psd(frequency_hz: ArrayLike, speed: float, road: str | float, w: float = 2.0) -> Array:
    """Road displacement PSD at a speed, ``G_z(f) = G_d(f/V)/V``.

    Parameters
    ----------
    frequency_hz : array_like
        Temporal frequencies [Hz].
    speed : float
        Vehicle speed ``V`` [m/s], > 0.
    road : str or float
        An ISO 8608 class letter (its geometric mean) or ``G_d(n0)`` [m^3].
    w : float
        Waviness [-], > 0 (ISO 8608: 2).

    Returns
    -------
    numpy.ndarray
        ``G_z(f)`` [m^2/Hz], one-sided.

    """
    V = float(validate_positive("speed", speed, "m/s"))
    return displacement_psd(np.divide(frequency_hz, V), road, w) / V


def velocity_psd(frequency_hz: ArrayLike, speed: float, road: str | float, w: float = 2.0) -> Array:
    """Road-speed PSD ``(2 pi f)^2 G_z(f)``; constant for ``w = 2``.

    Parameters
    ----------
    frequency_hz : array_like
        Temporal frequencies [Hz].
    speed : float
        Vehicle speed [m/s], > 0.
    road : str or float
        An ISO 8608 class letter (its geometric mean) or ``G_d(n0)`` [m^3].
    w : float
        Waviness [-], > 0 (ISO 8608: 2).

    Returns
    -------
    numpy.ndarray
        [(m/s)^2/Hz], one-sided.

    """
    f = np.asarray(frequency_hz)
    return np.asarray((2 * math.pi * f) ** 2 * temporal_psd(f, speed, road, w), dtype=np.float64)


def random_road(
    road: str | float,
    speed: float,
    duration: float,
    dt: float,
    seed: int | np.random.Generator | None = None,
    w: float = 2.0,
    n_band: tuple[float, float] = (0.011, 2.83),
    delay: float = 0.0,
) -> Record:
    """A seeded realisation of an ISO 8608 road as driven at ``speed``.

    Spectral synthesis: on the grid of the record's discrete Fourier
    transform, every bin inside the spatial band ``n_band`` (ISO 8608's 0.011
    to 2.83 cycles/m by default) gets the amplitude of ``G_z(f) df`` and a
    uniform random phase; the inverse transform gives a periodic record whose
    periodogram equals ``G_z`` on the band.

    Parameters
    ----------
    road : str or float
        An ISO 8608 class letter (its geometric mean) or ``G_d(n0)`` [m^3].
    speed : float
        Vehicle speed [m/s], > 0.
    duration, dt : float
        Length and step of the record [s].
    seed : int, Generator or None
        Seed of the phases.
    w : float
        Waviness [-], > 0 (ISO 8608: 2).
    n_band : tuple of float
        The spatial band [cycles/m].
    delay : float
        The same road met that much later [s] (a half car's rear wheel,
        ``wheelbase / speed``): each sine's phase is shifted by
        ``2 pi f delay``, exactly.

    Returns
    -------
    Record
        Road displacement [m] and its exact speed [m/s] (the derivative of
        the same sum of sines).

    """
    V = float(validate_positive("speed", speed, "m/s"))
    t, f, amplitude = _amplitudes(road, V, duration, dt, w, n_band)
    phase = random_generator(seed).uniform(0.0, 2 * math.pi, f.size)
    return _synthesis(t, f, amplitude * np.exp(1j * phase), float(delay))


def _amplitudes(
    road: str | float, V: float, duration: float, dt: float, w: float, n_band: tuple[float, float]
) -> tuple[Array, Array, Array]:
    """The record's times, its DFT frequencies and each bin's amplitude inside the band."""
    t = times(duration, dt)
    f = np.asarray(np.fft.rfftfreq(t.size, dt), dtype=np.float64)
    df = 1.0 / (t.size * dt)
    inside = (f >= n_band[0] * V) & (f <= n_band[1] * V) & (f > 0)
    amplitude = np.zeros_like(f)
    amplitude[inside] = np.sqrt(2.0 * temporal_psd(f[inside], V, road, w) * df)
    return t, f, amplitude


def _synthesis(t: Array, f: Array, phasors: NDArray[np.complex128], delay: float) -> Record:
    """The record ``sum a_k cos(2 pi f_k (t - delay) + phi_k)`` and its exact speed."""
    size = t.size
    # z(t) = sum a_k cos(2 pi f_k t + phi_k), written as an inverse real FFT.
    spectrum = 0.5 * size * phasors * np.exp(-2j * math.pi * f * delay)
    displacement = np.fft.irfft(spectrum, size)
    velocity = np.fft.irfft(spectrum * 2j * math.pi * f, size)
    return Record(t, velocity, displacement)


#: The coherence models of two parallel tracks (:func:`track_coherence`).
COHERENCES = ("identical", "independent", "isotropic")


def track_coherence(
    n: ArrayLike, track_width: float, model: str = "isotropic", w: float = 2.0
) -> Array:
    """The coherence of two parallel road tracks a track width apart.

    ``identical`` tracks have coherence 1, ``independent`` ones 0. An
    ``isotropic`` surface (Dodds and Robson, 1973; Kamash and Robson, 1978:
    its statistics the same in every direction, so that one profile PSD
    describes it) with the profile PSD ``G_d(n) ~ n^-w`` has the 2-D
    spectrum ``S(k) ~ k^-(w + 1)``, and the cross-spectrum of tracks ``B``
    apart is ``int S(sqrt(n^2 + m^2)) cos(2 pi m B) dm``. Basset's integral
    gives it in closed form: the coherence (real, the cross-spectrum over
    the profile PSD) is

        gamma(n) = 2 / Gamma(w/2) (pi n B)^(w/2) K_(w/2)(2 pi n B),

    with ``K`` the modified Bessel function of the second kind; 1 at
    ``n B = 0``, falling with ``n B`` (for ``w = 2``, ``x K_1(x)`` with
    ``x = 2 pi n B``: 0.5 at ``n B = 0.200``).

    Parameters
    ----------
    n : array_like
        Spatial frequency [cycles/m], >= 0.
    track_width : float
        The distance between the tracks [m], > 0.
    model : {"identical", "independent", "isotropic"}
        The coherence model.
    w : float
        The road's waviness [-], > 0 (ISO 8608: 2).

    Returns
    -------
    numpy.ndarray
        The coherence [-], in [0, 1], shaped as ``n``.

    Raises
    ------
    InputError
        For an unknown model, a track width that is not > 0 or a negative
        frequency.

    """
    B = float(validate_positive("track_width", track_width, "m"))
    waviness = float(validate_positive("w", w, ""))
    n = np.asarray(n, dtype=float)
    if np.any(n < 0) or not np.all(np.isfinite(n)):
        raise InputError("n [cycles/m] must be finite and >= 0")
    if model not in COHERENCES:
        raise InputError(f"coherence model = {model!r} is not allowed: use {', '.join(COHERENCES)}")
    if model != "isotropic":
        return np.full(n.shape, 1.0 if model == "identical" else 0.0)
    from scipy import special

    nu = waviness / 2.0
    x = 2 * math.pi * n * B
    with np.errstate(invalid="ignore", over="ignore"):
        gamma = 2.0 / special.gamma(nu) * (x / 2.0) ** nu * special.kv(nu, x)
    # x^nu K_nu(x) -> 2^(nu - 1) Gamma(nu) as x -> 0; K_nu underflows far out.
    return np.asarray(np.where(x == 0, 1.0, np.nan_to_num(gamma, nan=0.0)), dtype=np.float64)


def random_tracks(
    road: str | float,
    speed: float,
    duration: float,
    dt: float,
    track_width: float,
    model: str = "isotropic",
    seed: int | np.random.Generator | None = None,
    w: float = 2.0,
    n_band: tuple[float, float] = (0.011, 2.83),
    delay: float = 0.0,
) -> tuple[Record, Record]:
    """Seeded realisations of a road's left and right tracks with a coherence between them.

    Each bin of the record's transform (as :func:`random_road`) gets, with
    ``a`` its amplitude and ``gamma`` the coherence at its spatial frequency,
    ``Z_left = a (sqrt(gamma) e^(i phi_c) + sqrt(1 - gamma) e^(i phi_l))`` and
    ``Z_right = a (sqrt(gamma) e^(i phi_c) + sqrt(1 - gamma) e^(i phi_r))``
    for independent uniform phases: each track's expected PSD is the road's,
    their expected cross-spectrum ``gamma`` times it. ``identical`` tracks
    are one realisation twice, ``independent`` ones two of
    :func:`random_road`'s kind.

    Parameters
    ----------
    road : str or float
        An ISO 8608 class letter or ``G_d(n0)`` [m^3].
    speed : float
        Vehicle speed [m/s], > 0.
    duration, dt : float
        Length and step of the records [s].
    track_width : float
        The distance between the tracks [m], > 0.
    model : {"identical", "independent", "isotropic"}
        The coherence model (:func:`track_coherence`).
    seed : int, Generator or None
        Seed of the phases.
    w : float
        Waviness [-], > 0.
    n_band : tuple of float
        The spatial band [cycles/m].
    delay : float
        Both tracks met that much later [s] (the rear wheels), exactly.

    Returns
    -------
    left, right : Record
        Each track's displacement [m] and exact speed [m/s].

    """
    V = float(validate_positive("speed", speed, "m/s"))
    t, f, amplitude = _amplitudes(road, V, duration, dt, w, n_band)
    gamma = track_coherence(f / V, track_width, model, w)
    rng = random_generator(seed)
    common, left, right = (np.exp(1j * rng.uniform(0.0, 2 * math.pi, f.size)) for _ in range(3))
    shared, own = np.sqrt(gamma), np.sqrt(1.0 - gamma)
    return (
        _synthesis(t, f, amplitude * (shared * common + own * left), float(delay)),
        _synthesis(t, f, amplitude * (shared * common + own * right), float(delay)),
    )


def _event(t: Array, profile: Array, rate: Array) -> Record:
    return Record(t, rate, profile)


def bump(
    height: float, length: float, speed: float, duration: float, dt: float, start: float = 0.5
) -> Record:
    """A cosine bump ``h (1 - cos(2 pi x / L)) / 2`` of length ``L``, met at ``start``.

    Parameters
    ----------
    height : float
        ``h`` [m] (negative for a dip).
    length : float
        ``L`` [m], > 0.
    speed : float
        Vehicle speed [m/s], > 0.
    duration, dt : float
        Length and step of the record [s].
    start : float
        When the wheel reaches the event [s].

    Returns
    -------
    Record
        The road's displacement [m] and speed [m/s] under the wheel.

    """
    h = float(validate_value("height", height, "m", "finite", -math.inf))
    L = float(validate_positive("length", length, "m"))
    V = float(validate_positive("speed", speed, "m/s"))
    t = times(duration, dt)
    # Road distance into the event, held at its ends: the profile is then 0
    # before and after, and the speed 0 before (sin 0); after, it is cut.
    x = np.clip((t - start) * V, 0.0, L)
    profile = 0.5 * h * (1 - np.cos(2 * math.pi * x / L))
    rate = np.where(x < L, 0.5 * h * (2 * math.pi * V / L) * np.sin(2 * math.pi * x / L), 0.0)
    return _event(t, profile, rate)


def pothole(
    depth: float, length: float, speed: float, duration: float, dt: float, start: float = 0.5
) -> Record:
    """A cosine pothole of ``depth`` (a negative bump).

    Parameters
    ----------
    depth : float
        [m], > 0 for a hole.
    length : float
        Its length along the road [m], > 0.
    speed : float
        Vehicle speed [m/s], > 0.
    duration, dt : float
        Length and step of the record [s].
    start : float
        When the wheel reaches the event [s].

    Returns
    -------
    Record
        The road's displacement [m] and speed [m/s] under the wheel.

    """
    return bump(-float(depth), length, speed, duration, dt, start)


def road_step(
    height: float, rise: float, speed: float, duration: float, dt: float, start: float = 0.5
) -> Record:
    """A step of ``height`` with a half-cosine ramp over ``rise`` of road.

    Parameters
    ----------
    height : float
        [m].
    rise : float
        Length of the ramp along the road [m], > 0.
    speed : float
        Vehicle speed [m/s], > 0.
    duration, dt : float
        Length and step of the record [s].
    start : float
        When the wheel reaches the event [s].

    Returns
    -------
    Record
        The road's displacement [m] and speed [m/s] under the wheel.

    """
    h = float(validate_value("height", height, "m", "finite", -math.inf))
    L = float(validate_positive("rise", rise, "m"))
    V = float(validate_positive("speed", speed, "m/s"))
    t = times(duration, dt)
    x = np.clip((t - start) * V, 0.0, L)  # held at the ramp's ends, as in bump
    profile = 0.5 * h * (1 - np.cos(math.pi * x / L))
    rate = np.where(x < L, 0.5 * h * (math.pi * V / L) * np.sin(math.pi * x / L), 0.0)
    return _event(t, profile, rate)
