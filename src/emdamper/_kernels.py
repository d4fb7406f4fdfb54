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
    "FEATURE_COLUMNS",
    "KERNELS",
    "checked_copy",
    "device_features",
    "rational_on_imaginary_axis",
    "real_roots",
]

# What _best evaluates at s = j omega: the magnitude, the phase [deg] or
# minus the real part of a rational function.
MAGNITUDE, PHASE_DEG, NEGATIVE_REAL_PART = 0, 1, 2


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


#: A quadratic's coefficients (highest power first), or a row's.
Triple = tuple[float, float, float]


def _value(kind: int, num: Triple, den: Triple, u: float) -> float:
    w = np.sqrt(u)
    re_n, im_n = num[2] - num[0] * u, num[1] * w
    re_d, im_d = den[2] - den[0] * u, den[1] * w
    if kind == MAGNITUDE:
        # One square root of the squared moduli' quotient: hypot (two, each
        # guarding against overflow) cost as much as the root finding. The
        # squares stay far inside the doubles' range for any device; hypot
        # takes over where they would not.
        top = re_n * re_n + im_n * im_n
        bottom = re_d * re_d + im_d * im_d
        # (the bounds' exact values do not matter, only that both squares are
        # well inside the range: tests/test_feature_algebra.py mixes scales)
        if 1e-290 < top < 1e290 and 1e-290 < bottom < 1e290:  # pragma: no mutate
            return float(np.sqrt(top / bottom))
        return float(np.hypot(re_n, im_n) / np.hypot(re_d, im_d))
    re = re_n * re_d + im_n * im_d
    im = im_n * re_d - re_n * im_d
    if kind == PHASE_DEG:
        return float(np.degrees(np.arctan2(im, re)))
    return float(-re / (re_d * re_d + im_d * im_d))


def _best(
    a: float,
    b: float,
    c: float,
    d: float,
    kind: int,
    num: Triple,
    den: Triple,
) -> tuple[float, float]:
    # The best maximum of kind where a u^3 + b u^2 + c u + d falls from + to -.
    r1, r2, r3 = _cubic(a, b, c, d)
    best_u, best = _NAN, -np.inf
    for r in (r1, r2, r3):
        if not r > 0.0:
            continue
        if not (3.0 * a * r + 2.0 * b) * r + c < 0.0:
            continue
        value = _value(kind, num, den, r)
        if value > best:  # pragma: no mutate (>= differs on a tie: either root is best)
            best_u, best = r, value
    return best_u, (best if best_u == best_u else _NAN)


# --- every feature of a device in one pass ----------------------------------

#: The fields of :class:`~emdamper.features.Features` that
#: :func:`device_features` writes, in order (``has_*`` as 0 or 1).
FEATURE_COLUMNS = (
    "resonance_frequency_hz",
    "resonant_force_gain",
    "static_force_gain",
    "impedance_resonance_frequency_hz",
    "resonant_impedance_gain",
    "static_impedance_gain",
    "peak_phase_frequency_hz",
    "peak_phase_deg",
    "phase_at_force_resonance_deg",
    "bandwidth_hz",
    "natural_frequency_hz",
    "damping_ratio",
    "high_frequency_impedance",
    "active_band_start_hz",
    "active_band_end_hz",
    "has_active_band",
    "active_band_min_frequency_hz",
    "active_band_min_real_part",
)

_TO_HZ = 0.15915494309189535  # 1 / (2 pi): sqrt(u) [rad/s] to [Hz]


def _sum(x: float, y: float, z: float = 0.0) -> float:
    # x + y + z, exactly 0 where it is below the terms' rounding level: the
    # coefficients are sums of products that cancel exactly for some devices
    # (a pole-zero cancellation makes |H_v| constant, say), and their
    # rounding noise would put spurious stationary points anywhere.
    total = x + y + z
    scale = np.abs(x) + np.abs(y) + np.abs(z)
    return 0.0 if np.abs(total) <= 8.0 * 2.220446049250313e-16 * scale else total


def _squared_modulus(c: Triple) -> tuple[float, float, float]:
    # |c0 - c2 u + j w c1|^2 = c2^2 u^2 + (c1^2 - 2 c0 c2) u + c0^2.
    return c[0] * c[0], _sum(c[1] * c[1], -2.0 * c[2] * c[0]), c[2] * c[2]


def _quotient_stationary(
    n2: float, n1: float, n0: float, d2: float, d1: float, d0: float
) -> tuple[float, float, float]:
    # N' D - N D' for quadratics N, D in u: the cubic terms cancel exactly.
    return _sum(n2 * d1, -n1 * d2), 2.0 * _sum(n2 * d0, -n0 * d2), _sum(n1 * d0, -n0 * d1)


def _real_part(num: Triple, den: Triple) -> tuple[float, float, float]:
    # Re(N(j w) conj(D(j w))) as a quadratic in u: it has the sign of Re(N/D).
    n2, n1, n0 = num[0], num[1], num[2]
    d2, d1, d0 = den[0], den[1], den[2]
    return n2 * d2, _sum(n1 * d1, -n0 * d2, -n2 * d0), n0 * d0


def _magnitude_peak(num: Triple, den: Triple) -> tuple[float, float]:
    # (u, |H|) at the largest interior maximum of |num / den| on s = j omega.
    n2, n1, n0 = _squared_modulus(num)
    d2, d1, d0 = _squared_modulus(den)
    a2, a1, a0 = _quotient_stationary(n2, n1, n0, d2, d1, d0)
    return _best(0.0, a2, a1, a0, MAGNITUDE, num, den)


def _row(a: NDArray[np.float64], i: int) -> Triple:
    return a[i, 0], a[i, 1], a[i, 2]


def device_features(
    num_a: NDArray[np.float64],
    den_a: NDArray[np.float64],
    num_v: NDArray[np.float64],
    den_v: NDArray[np.float64],
    num_t: NDArray[np.float64],
    den_t: NDArray[np.float64],
    imaginary_1: NDArray[np.float64],
    imaginary_0: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:
    """Every feature of each row (a device and gain), in one pass.

    The rows hold ``H_a``, ``H_v`` and ``c_t`` (numerators and denominators,
    highest power first) and ``imaginary_1 u + imaginary_0``, the linear
    ``Q(u)`` with ``omega Q = Im(N_v conj D)`` (expanded so that it does not
    cancel). On
    ``s = j omega`` each squared magnitude, real part and phase condition is
    a polynomial of degree <= 3 in ``u = omega^2``: the peaks are where
    ``N' D - N D'`` (or the phase's cubic) falls through zero, the -3 dB
    bandwidth where ``|H_a|^2 = |H_a(0)|^2 / 2`` for the last time, the
    active band where ``Re c_t`` is negative. ``out`` gets
    :data:`FEATURE_COLUMNS` in their units, NaN where a feature does not
    exist. The phases are of ``F/v = -H_v`` on its -180 deg branch,
    ``arg(H_v) - 180`` (``arg H_v`` is the principal angle: ``Re H_v >= 0``).
    """
    for i in range(out.shape[0]):
        # The rows as tuples, not array views: compiled, a view passed to a
        # helper costs reference counting that doubled the kernel's time.
        na, da = _row(num_a, i), _row(den_a, i)
        nv, dv = _row(num_v, i), _row(den_v, i)
        nt, dt = _row(num_t, i), _row(den_t, i)
        # |H_a| and |H_v|: peaks where d|H|^2/du changes sign + to -.
        u_a, out[i, 1] = _magnitude_peak(na, da)
        out[i, 0] = np.sqrt(u_a) * _TO_HZ
        out[i, 2] = np.abs(na[2] / da[2])
        u_v, out[i, 4] = _magnitude_peak(nv, dv)
        out[i, 3] = np.sqrt(u_v) * _TO_HZ
        out[i, 5] = np.abs(nv[2] / dv[2])
        # The phase of H_v: atan2(omega Q, P) is stationary where
        # (Q + 2 u Q') P - 2 u Q P' changes sign (a cubic).
        p2, p1, p0 = _real_part(nv, dv)
        q1, q0 = imaginary_1[i], imaginary_0[i]
        u_p, peak = _best(
            -q1 * p2,
            _sum(q1 * p1, -3.0 * q0 * p2),
            _sum(3.0 * q1 * p0, -q0 * p1),
            q0 * p0,
            PHASE_DEG,
            nv,
            dv,
        )
        out[i, 6] = np.sqrt(u_p) * _TO_HZ
        out[i, 7] = peak - 180.0
        # The phase at the force resonance, arg(N_v conj D_v) in real
        # arithmetic: none without a resonance, nor on an undamped pole
        # (D_v = 0 there, and the angle of 0 means nothing).
        out[i, 8] = _NAN
        if u_a == u_a and (dv[2] - dv[0] * u_a != 0.0 or dv[1] != 0.0):
            out[i, 8] = _value(PHASE_DEG, nv, dv, u_a) - 180.0
        # -3 dB: N(u) D(0) - N(0) D(u) / 2 = 0 for |H_a|^2 = N / D; the
        # largest positive root.
        sa2, sa1, sa0 = _squared_modulus(na)
        qa2, qa1, qa0 = _squared_modulus(da)
        r1, r2, _ = _cubic(
            0.0,
            sa2 * qa0 - 0.5 * sa0 * qa2,
            sa1 * qa0 - 0.5 * sa0 * qa1,
            sa0 * qa0 - 0.5 * sa0 * qa0,
        )
        top = _NAN
        for r in (r1, r2):
            if r > 0.0 and not r <= top:
                top = r
        out[i, 9] = np.sqrt(top) * _TO_HZ
        # The closed loop's poles for the gain, from c_t's denominator.
        out[i, 10] = np.sqrt(dt[2] / dt[0]) * _TO_HZ
        out[i, 11] = dt[1] / (2.0 * np.sqrt(dt[0] * dt[2]))
        out[i, 12] = np.abs(nv[0] / dv[0])
        # The active band: Re c_t < 0 between the positive roots of P(u)
        # (leading coefficient n2 d2 >= 0), or beyond the one root of a
        # falling line when n2 = 0.
        t2, t1, t0 = _real_part(nt, dt)
        r1, r2, _ = _cubic(0.0, t2, t1, t0)
        r1 = r1 if r1 > 0.0 else _NAN
        r2 = r2 if r2 > 0.0 else _NAN
        low, high = (r2, r1) if r2 < r1 or r1 != r1 else (r1, r2)
        two = high == high
        unbounded = not two and low == low and t2 == 0.0 and t1 < 0.0
        exists = two or unbounded
        out[i, 13] = np.sqrt(low) * _TO_HZ if exists else _NAN
        out[i, 14] = np.sqrt(high) * _TO_HZ if two else (np.inf if unbounded else _NAN)
        out[i, 15] = 1.0 if exists else 0.0
        # Its minimum, the maximum of -Re c_t: the same search, signs flipped
        # (only where there is a band: most devices at c_a = 0 have none).
        out[i, 16] = out[i, 17] = _NAN
        if exists:
            e2, e1, e0 = _squared_modulus(dt)
            m2, m1, m0 = _quotient_stationary(t2, t1, t0, e2, e1, e0)
            u_min, negative = _best(0.0, -m2, -m1, -m0, NEGATIVE_REAL_PART, nt, dt)
            if u_min == u_min and negative > 0.0:
                out[i, 16] = np.sqrt(u_min) * _TO_HZ
                out[i, 17] = -negative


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
        "_best",
        "_sum",
        "_squared_modulus",
        "_quotient_stationary",
        "_real_part",
        "_magnitude_peak",
        "_row",
        "device_features",
        "_in_range",
        "checked_copy",
    ),
    small={
        "rational_on_imaginary_axis": 2048,
        "real_roots": 64,
        "device_features": 16,
        "checked_copy": 65536,
    },
)
