"""The loops of the device core: responses and exact stationary points.

Written as plain Python and run through :data:`KERNELS`: as they are for a
few devices (a command on one device never waits for numba's start-up), and
compiled by numba, cached on disk, for batches and long frequency grids.
Each wing that needs compiled loops has a ``_kernels`` module of its own
beside the code it serves.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from emdamper._jit import Kernels

__all__ = [
    "KERNELS",
    "KINDS",
    "best_maximum",
    "checked_copy",
    "rational_on_imaginary_axis",
    "real_roots",
]

#: What :func:`best_maximum` evaluates at ``s = j omega``, by name: the
#: magnitude, the phase [deg] or minus the real part of a rational function.
MAGNITUDE, PHASE_DEG, NEGATIVE_REAL_PART = 0, 1, 2
KINDS = {"magnitude": MAGNITUDE, "phase_deg": PHASE_DEG, "negative_real_part": NEGATIVE_REAL_PART}


def rational_on_imaginary_axis(
    coefficients: NDArray[np.float64], omega: NDArray[np.float64], out: NDArray[np.complex128]
) -> None:
    """Fill ``out[i, j] = N_i(j omega_j) / D_i(j omega_j)`` for degree-2 ``N_i``, ``D_i``.

    ``coefficients[i] = [n2, n1, n0, d2, d1, d0]``. On ``s = j omega`` a
    degree-2 polynomial is ``(c0 - c2 omega^2) + j c1 omega``, so the quotient
    takes ten real operations and one division per point, fused into a single
    pass over the output (NumPy would make a temporary array per operation).
    """
    for i in range(coefficients.shape[0]):
        n2, n1, n0 = coefficients[i, 0], coefficients[i, 1], coefficients[i, 2]
        d2, d1, d0 = coefficients[i, 3], coefficients[i, 4], coefficients[i, 5]
        for j in range(omega.shape[0]):
            w = omega[j]
            w2 = w * w
            re_n = n0 - n2 * w2
            im_n = n1 * w
            re_d = d0 - d2 * w2
            im_d = d1 * w
            scale = 1.0 / (re_d * re_d + im_d * im_d)
            out[i, j] = complex(
                (re_n * re_d + im_n * im_d) * scale, (im_n * re_d - re_n * im_d) * scale
            )


def _in_range(v: float, lower: float, inclusive: bool, allow_inf: bool) -> bool:
    return (v >= lower if inclusive else v > lower) and (allow_inf or v < np.inf)


def checked_copy(
    values: NDArray[np.float64],
    lower: float,
    inclusive: bool,
    allow_inf: bool,
    out: NDArray[np.float64],
) -> int:
    """Copy ``values`` (1-D) into ``out``; the index of the first value out of range, else -1.

    In range: ``>= lower`` (``> lower`` unless ``inclusive``), and below
    ``+inf`` unless ``allow_inf``; NaN never is. The copy and the check in
    one pass, where NumPy needs a pass for each (a frequency grid may hold
    1e7 values): the pass counts the values in range, which vectorises where
    stopping at the first one out of range would not; only a grid that fails
    is read again, for where.
    """
    n = values.shape[0]
    good = 0
    for k in range(n):
        v = values[k]
        out[k] = v
        good += _in_range(v, lower, inclusive, allow_inf)
    if good == n:
        return -1
    for k in range(n):
        if not _in_range(values[k], lower, inclusive, allow_inf):
            return k
    return -1  # pragma: no cover - unreachable: fewer than n were in range


# --- polynomial roots, one device at a time ---------------------------------

_NAN = np.nan


def _quadratic(a: float, b: float, c: float) -> tuple[float, float]:
    # Real roots of a x^2 + b x + c, NaN where complex or absent. The form
    # q = -(b + sign(b) sqrt(disc))/2, roots q/a and c/q, never cancels.
    if a == 0.0:
        if b == 0.0:
            return _NAN, _NAN
        return -c / b, _NAN
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return _NAN, _NAN
    q = -0.5 * (b + np.copysign(np.sqrt(disc), b))
    if q == 0.0:
        return 0.0, 0.0
    return q / a, c / q


def _newton(a: float, b: float, c: float, d: float, x: float) -> float:
    # Polish a root of a x^3 + b x^2 + c x + d; a step larger than half the
    # root means a (nearly) multiple root, where the estimate is kept.
    for _ in range(3):
        value = ((a * x + b) * x + c) * x + d
        slope = (3.0 * a * x + 2.0 * b) * x + c
        if slope == 0.0 or value == 0.0:
            break
        step = value / slope
        if not np.abs(step) < 0.5 * np.abs(x) + 1e-300:
            break
        x -= step
    return x


def _cubic(a: float, b: float, c: float, d: float) -> tuple[float, float, float]:
    """Real roots of ``a x^3 + b x^2 + c x + d`` (NaN for complex or absent ones).

    The root of largest magnitude comes from the trigonometric or Cardano
    formula (accurate relative to itself); the other two from deflating it
    with whichever coefficient pair does not cancel, then the stable
    quadratic formula; every root is polished by Newton steps on the
    original cubic. Roots many decades apart keep their relative accuracy.
    """
    if a == 0.0:
        r1, r2 = _quadratic(b, c, d)
        if b != 0.0:
            r1 = _newton(0.0, b, c, d, r1)
            r2 = _newton(0.0, b, c, d, r2)
        return r1, r2, _NAN
    B, C, D = b / a, c / a, d / a
    shift = B / 3.0
    p = C - B * shift
    q = (2.0 * shift * shift - C) * shift + D
    half_q = 0.5 * q
    third_p = p / 3.0
    disc = half_q * half_q + third_p * third_p * third_p
    if disc > 0.0:
        # One real root (Cardano), written so that neither term cancels.
        u = np.cbrt(-half_q - np.copysign(np.sqrt(disc), half_q))
        t = u - third_p / u if u != 0.0 else 0.0
        r = t - shift
    else:
        # Three real roots: the trigonometric form; keep the largest in size.
        m = 2.0 * np.sqrt(-third_p) if third_p < 0.0 else 0.0
        r = -shift
        if m > 0.0:
            argument = min(1.0, max(-1.0, 3.0 * q / (p * m)))
            theta = np.arccos(argument) / 3.0
            for k in range(3):
                candidate = m * np.cos(theta - 2.0 * np.pi * k / 3.0) - shift
                if np.abs(candidate) > np.abs(r):
                    r = candidate
    r = _newton(1.0, B, C, D, r)
    # Deflate: x^3 + B x^2 + C x + D = (x - r)(x^2 + e x + f).
    if r == 0.0:
        e, f = B, C
    else:
        f = -D / r
        # e = B + r or e = (f - C)/r: take the one with the smaller error bound.
        if max(np.abs(B), np.abs(r)) <= max(np.abs(f), np.abs(C)) / np.abs(r):
            e = B + r
        else:
            e = (f - C) / r
    r2, r3 = _quadratic(1.0, e, f)
    if r2 == r2:
        r2 = _newton(1.0, B, C, D, r2)
        r3 = _newton(1.0, B, C, D, r3)
    return r, r2, r3


def real_roots(coefficients: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """Real roots of each row of ``coefficients`` (degree <= 3, highest first).

    ``out`` has one column fewer than ``coefficients``; NaN fills the slots
    of complex or absent roots.
    """
    size = coefficients.shape[1]
    for i in range(coefficients.shape[0]):
        row = coefficients[i]
        if size == 4:
            r1, r2, r3 = _cubic(row[0], row[1], row[2], row[3])
            out[i, 0], out[i, 1], out[i, 2] = r1, r2, r3
        elif size == 3:
            r1, r2, r3 = _cubic(0.0, row[0], row[1], row[2])
            out[i, 0], out[i, 1] = r1, r2
        else:
            out[i, 0] = -row[1] / row[0] if row[0] != 0.0 else _NAN


def _value(kind: int, num: NDArray[np.float64], den: NDArray[np.float64], u: float) -> float:
    w = np.sqrt(u)
    re_n, im_n = num[2] - num[0] * u, num[1] * w
    re_d, im_d = den[2] - den[0] * u, den[1] * w
    if kind == MAGNITUDE:
        return float(np.hypot(re_n, im_n) / np.hypot(re_d, im_d))
    re = re_n * re_d + im_n * im_d
    im = im_n * re_d - re_n * im_d
    if kind == PHASE_DEG:
        return float(np.degrees(np.arctan2(im, re)))
    return float(-re / (re_d * re_d + im_d * im_d))


def best_maximum(
    derivative: NDArray[np.float64],
    kind: int,
    num: NDArray[np.float64],
    den: NDArray[np.float64],
    u_out: NDArray[np.float64],
    value_out: NDArray[np.float64],
) -> None:
    """Per row: the best interior maximum of a function of ``u = omega^2``.

    ``derivative[i]`` (4 coefficients, a cubic or a padded quadratic) has the
    sign of the function's derivative; its positive roots where it falls
    from + to - are maxima, and the one with the largest value of ``kind``
    (evaluated from ``num[i]/den[i]`` at ``s = j sqrt(u)``) is kept. NaN when
    there is none.
    """
    for i in range(derivative.shape[0]):
        a, b, c, d = derivative[i, 0], derivative[i, 1], derivative[i, 2], derivative[i, 3]
        r1, r2, r3 = _cubic(a, b, c, d)
        best_u, best = _NAN, -np.inf
        for r in (r1, r2, r3):
            if not r > 0.0:
                continue
            if not (3.0 * a * r + 2.0 * b) * r + c < 0.0:
                continue
            value = _value(kind, num[i], den[i], r)
            if value > best:
                best_u, best = r, value
        u_out[i] = best_u
        value_out[i] = best if best_u == best_u else _NAN


#: The kernels above, each after the ones it calls, and the work (devices, or
#: devices times frequencies) up to which an entry kernel runs as plain
#: Python: there a device's roots take tens of microseconds and a response
#: point one or two, far less than importing numba.
KERNELS = Kernels(
    globals(),
    (
        "rational_on_imaginary_axis",
        "_quadratic",
        "_newton",
        "_cubic",
        "real_roots",
        "_value",
        "best_maximum",
        "_in_range",
        "checked_copy",
    ),
    small={
        "rational_on_imaginary_axis": 2048,
        "real_roots": 64,
        "best_maximum": 64,
        "checked_copy": 65536,
    },
)
