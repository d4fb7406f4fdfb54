"""ISO 2631-1 frequency weightings and comfort bands.

Each weighting is the product of four factors (ISO 2631-1:1997, Annex A;
parameters as tabulated in ISO 8041), with ``omega_i = 2 pi f_i``:

* high-pass band limit ``s^2 / (s^2 + sqrt(2) omega_1 s + omega_1^2)``;
* low-pass band limit ``omega_2^2 / (s^2 + sqrt(2) omega_2 s + omega_2^2)``;
* acceleration-velocity transition
  ``(1 + s/omega_3) / (1 + s/(Q_4 omega_4) + s^2/omega_4^2)``;
* upward step ``(s^2 + s omega_5/Q_5 + omega_5^2) / (s^2 + s omega_6/Q_6 + omega_6^2)``
  (absent for ``Wd``).

``Wk`` (vertical, seated): ``f1 = 0.4``, ``f2 = 100``, ``f3 = f4 = 12.5`` Hz,
``Q4 = 0.63``, ``f5 = 2.37`` Hz, ``Q5 = 0.91``, ``f6 = 3.35`` Hz, ``Q6 = 0.91``.
``Wd`` (horizontal): ``f1 = 0.4``, ``f2 = 100``, ``f3 = f4 = 2`` Hz, ``Q4 = 0.63``.

The weighting is realised as a cascade of the four second-order sections (far
better conditioned than one eighth-order polynomial), so that weighted RMS
values follow exactly from a Lyapunov equation of the augmented system.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.errors import InputError

__all__ = [
    "COMFORT_BANDS",
    "SEAT_WEIGHTINGS",
    "WEIGHTINGS",
    "Weighting",
    "append_weightings",
    "comfort_band",
    "weighting",
]

Array = NDArray[np.float64]

#: A seat's accelerations (a full car's, ``build_full_ride(seat=...)``) and
#: the ISO 2631-1 weighting of each axis, with the name of its weighted RMS.
SEAT_WEIGHTINGS = {
    "seat_vertical_acceleration": ("weighted_seat_vertical_acceleration", "Wk"),
    "seat_lateral_acceleration": ("weighted_seat_lateral_acceleration", "Wd"),
}

#: Reactions to vibration against the weighted RMS acceleration [m/s^2]
#: (ISO 2631-1:1997, Annex C.2.3, public transport); the bands overlap.
COMFORT_BANDS: tuple[tuple[float, float, str], ...] = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)


def comfort_band(weighted_rms: ArrayLike) -> str | NDArray[np.object_]:
    """The ISO 2631-1 reaction(s) for a weighted RMS acceleration, joined by " / ".

    Parameters
    ----------
    weighted_rms : float or array_like
        The weighted RMS acceleration [m/s^2] (one design, or a sweep).

    Returns
    -------
    str or numpy.ndarray of str
        For a float, its reactions (``""`` when not finite: an unstable loop
        has no stationary value); for an array, an object array of them.

    """
    if isinstance(weighted_rms, float | int):  # one design: no arrays
        return " / ".join(label for low, high, label in COMFORT_BANDS if low <= weighted_rms < high)
    values = np.asarray(weighted_rms, dtype=float)  # pragma: no mutate (ints compare alike)
    # One bit per band the value falls in; each distinct set is labelled once.
    code = np.zeros(values.shape, dtype=np.int64)
    for bit, (low, high, _) in enumerate(COMFORT_BANDS):
        code |= ((low <= values) & (values < high)).astype(np.int64) << bit
    distinct, where = np.unique(code, return_inverse=True)
    labels = np.array(
        [
            " / ".join(label for bit, (_, _, label) in enumerate(COMFORT_BANDS) if c >> bit & 1)
            for c in distinct
        ],
        dtype=object,
    )
    if values.ndim == 0:
        return str(labels[0])
    # numpy 2 returns the inverse in the input's shape, numpy 1 flat.
    return labels[where.reshape(values.shape)]  # pragma: no mutate


@dataclass(frozen=True)
class Weighting:
    """A frequency weighting as second-order sections in ``s``.

    Attributes
    ----------
    name : str
        ``"Wk"`` or ``"Wd"``.
    sections : tuple
        Per section, the ``(numerator, denominator)`` coefficients in ``s``
        [rad/s], highest power first; their product is the weighting [-].

    """

    name: str
    sections: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...]

    def __call__(self, frequency_hz: ArrayLike) -> NDArray[np.complex128]:
        """The weighting's complex response at ``frequency_hz`` [Hz]."""
        s = 2j * np.pi * np.asarray(frequency_hz)
        factors = [np.polyval(num, s) / np.polyval(den, s) for num, den in self.sections]
        return np.asarray(np.prod(factors, axis=0))

    def state_space(self) -> tuple[Array, Array, Array, Array]:
        """The cascade as a state-space system (single input, single output), cached.

        Returns
        -------
        A, B, C, D : numpy.ndarray
            Read-only; the input is an acceleration [m/s^2], the output its
            weighted value [m/s^2].

        """
        return _realisation(self.sections)


@functools.cache
def _realisation(
    sections: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...],
) -> tuple[Array, Array, Array, Array]:
    # Second-order sections in series: x_i' = A_i x_i + B_i u_i, u_{i+1} = C_i x_i + D_i u_i.
    from scipy import signal  # slow to import: kept out of start-up

    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.ones((1, 1))
    for num, den in sections:
        a2, b2, c2, d2 = signal.tf2ss(num, den)
        n1, n2 = A.shape[0], a2.shape[0]
        A_new = np.zeros((n1 + n2, n1 + n2))
        A_new[:n1, :n1] = A
        A_new[n1:, :n1] = b2 @ C
        A_new[n1:, n1:] = a2
        B = np.vstack([B, b2 @ D])
        C = np.hstack([d2 @ C, c2])
        D = d2 @ D
        A = A_new
    for matrix in (A, B, C, D):
        matrix.setflags(write=False)  # shared by every caller of the cache
    return A, B, C, D


def _sections(
    f1: float,
    f2: float,
    f3: float,
    f4: float,
    q4: float,
    step: tuple[float, ...] | None,
) -> tuple[tuple[tuple[float, ...], tuple[float, ...]], ...]:
    w1, w2, w3, w4 = (2 * math.pi * f for f in (f1, f2, f3, f4))
    sections = [
        ((1.0, 0.0, 0.0), (1.0, math.sqrt(2) * w1, w1**2)),
        ((w2**2,), (1.0, math.sqrt(2) * w2, w2**2)),
        ((w4**2 / w3, w4**2), (1.0, w4 / q4, w4**2)),
    ]
    if step is not None:
        f5, q5, f6, q6 = step
        w5, w6 = 2 * math.pi * f5, 2 * math.pi * f6
        sections.append(((1.0, w5 / q5, w5**2), (1.0, w6 / q6, w6**2)))
    return tuple(sections)


#: ISO 8041 parameters of each weighting: f1, f2, f3, f4 [Hz], Q4 [-] and the
#: upward step (f5 [Hz], Q5 [-], f6 [Hz], Q6 [-]) or None.
_ISO_8041: dict[str, tuple[float, float, float, float, float, tuple[float, ...] | None]] = {
    "Wk": (0.4, 100.0, 12.5, 12.5, 0.63, (2.37, 0.91, 3.35, 0.91)),
    "Wd": (0.4, 100.0, 2.0, 2.0, 0.63, None),
}


class _Weightings(Mapping[str, Weighting]):
    """The weightings by name, each built when asked for (a few operations).

    Nothing is computed at import, so that every use of a weighting runs the
    code that builds it (mutation testing sees which tests depend on it).
    """

    def __getitem__(self, name: str) -> Weighting:
        return Weighting(name, _sections(*_ISO_8041[name]))

    def __iter__(self) -> Iterator[str]:
        return iter(_ISO_8041)

    def __len__(self) -> int:
        return len(_ISO_8041)


#: ``Wk`` and ``Wd`` by name (a read-only mapping).
WEIGHTINGS: Mapping[str, Weighting] = _Weightings()


def weighting(name: str) -> Weighting:
    """One of the ISO 2631-1 frequency weightings.

    Parameters
    ----------
    name : {"Wk", "Wd"}
        Vertical (seated) or horizontal.

    Returns
    -------
    Weighting
        Its second-order sections.

    Raises
    ------
    InputError
        For another name.

    """
    try:
        return WEIGHTINGS[name]
    except KeyError:
        raise InputError(f"weighting {name!r} is not one of {', '.join(WEIGHTINGS)}") from None


def append_weightings(
    A: NDArray[np.float64],
    B: NDArray[np.float64],
    C_acc: NDArray[np.float64],
    D_acc: NDArray[np.float64],
    names: tuple[str, ...],
) -> tuple[
    NDArray[np.float64],
    NDArray[np.float64],
    dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]],
]:
    """A system with weighting filters driven by its acceleration output appended.

    Parameters
    ----------
    A, B : numpy.ndarray
        The system [1/s, and the states' units per input's], ``(..., n, n)``
        and ``(n, k)``.
    C_acc, D_acc : numpy.ndarray
        Its acceleration output ``C_acc x + D_acc . u`` [m/s^2], ``(..., n)``
        and ``(k,)``.
    names : tuple of str
        The weightings (``"Wk"``, ``"Wd"``), each one filter's states.

    Returns
    -------
    A, B : numpy.ndarray
        The augmented system, the filters' states after the system's.
    rows : dict of str to (numpy.ndarray, numpy.ndarray)
        Per weighting, the ``(C row, D)`` of its weighted acceleration
        [m/s^2].

    """
    n = A.shape[-1]  # pragma: no mutate (A is square: its last two axes are both n)
    batch = A.shape[:-2]
    filters = [weighting(name).state_space() for name in names]
    # (a filter's B has as many rows as its A)
    size = n + sum(f[0].shape[0] for f in filters)  # pragma: no mutate
    augmented = np.zeros((*batch, size, size))
    augmented[..., :n, :n] = A
    inputs = np.zeros((size, B.shape[1]))
    inputs[:n] = B
    rows: dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}
    start = n
    # (one filter per name by construction; each filter's A is square)
    for name, (Af, Bf, Cf, Df) in zip(names, filters, strict=True):  # pragma: no mutate
        stop = start + Af.shape[0]  # pragma: no mutate
        augmented[..., start:stop, :n] = Bf @ C_acc[..., None, :]
        augmented[..., start:stop, start:stop] = Af
        inputs[start:stop] = Bf * D_acc[None, :]
        C = np.zeros((*batch, size))
        C[..., :n] = Df[0, 0] * C_acc
        C[..., start:stop] = Cf[0]
        rows[name] = (C, Df[0, 0] * D_acc)
        start = stop
    return augmented, inputs, rows
