"""Compiled loops (numba) for work that NumPy array operations do poorly.

Imported lazily by the functions that need it, so ``import emdamper`` does
not pay for numba's start-up. Kernels are cached on disk after their first
compilation.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from emdamper.rational import MAGNITUDE, PHASE_DEG

__all__ = [
    "best_maximum",
    "bilinear",
    "rational_on_imaginary_axis",
    "real_roots",
    "stationary_moments",
]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def rational_on_imaginary_axis(
    coefficients: NDArray[np.float64], omega: NDArray[np.float64], out: NDArray[np.complex128]
) -> None:  # pragma: no cover - compiled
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


# --- polynomial roots, one device at a time ---------------------------------

_NAN = np.nan


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _quadratic(a: float, b: float, c: float) -> tuple[float, float]:  # pragma: no cover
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


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _newton(a: float, b: float, c: float, d: float, x: float) -> float:  # pragma: no cover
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


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _cubic(
    a: float, b: float, c: float, d: float
) -> tuple[float, float, float]:  # pragma: no cover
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


@numba.njit(cache=True, nogil=True, error_model="numpy")
def real_roots(
    coefficients: NDArray[np.float64], out: NDArray[np.float64]
) -> None:  # pragma: no cover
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


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _value(
    kind: int, num: NDArray[np.float64], den: NDArray[np.float64], u: float
) -> float:  # pragma: no cover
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


@numba.njit(cache=True, nogil=True, error_model="numpy")
def best_maximum(
    derivative: NDArray[np.float64],
    kind: int,
    num: NDArray[np.float64],
    den: NDArray[np.float64],
    u_out: NDArray[np.float64],
    value_out: NDArray[np.float64],
) -> None:  # pragma: no cover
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


# --- time stepping ------------------------------------------------------------


@numba.njit(cache=True, nogil=True, error_model="numpy")
def linear_states(
    Phi: NDArray[np.float64],
    G_u: NDArray[np.float64],
    G_d: NDArray[np.float64],
    U: NDArray[np.float64],
    foh: bool,
    x0: NDArray[np.float64],
    device: NDArray[np.int64],
    record: NDArray[np.int64],
    X: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """``X[b, k] = x_k`` of ``x_{k+1} = Phi x_k + G_u u_k + G_d d_k`` for each batch row.

    Batch row ``b`` pairs device ``device[b]`` (``Phi``, ``G_u``, ``G_d``)
    with input record ``record[b]`` (``U[r]``, shape ``(K, m)``) and starts
    from ``x0[b]``; ``d_k = u_{k+1} - u_k`` under a first-order hold, 0 under
    a zero-order hold. ``X[b, 0] = x0[b]``.
    """
    n = Phi.shape[1]
    m = U.shape[2]
    steps = U.shape[1]
    x = np.empty(n)
    new = np.empty(n)
    for b in range(X.shape[0]):
        d = device[b]
        r = record[b]
        for i in range(n):
            x[i] = x0[b, i]
        for k in range(steps):
            for i in range(n):
                X[b, k, i] = x[i]
            if k == steps - 1:
                break
            for i in range(n):
                acc = 0.0
                for j in range(n):
                    acc += Phi[d, i, j] * x[j]
                for j in range(m):
                    u = U[r, k, j]
                    acc += G_u[d, i, j] * u
                    if foh:
                        acc += G_d[d, i, j] * (U[r, k + 1, j] - u)
                new[i] = acc
            for i in range(n):
                x[i] = new[i]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _limited(
    request: float, v_eq: float, force_limit: float, power_limit: float
) -> float:  # pragma: no cover
    # The force limit, then the power limit |F v_eq| <= P, as a force limit
    # P/|v_eq| that relaxes as the speed falls.
    force = min(force_limit, max(-force_limit, request))
    if power_limit < np.inf and v_eq != 0.0:
        cap = power_limit / np.abs(v_eq)
        force = min(cap, max(-cap, force))
    return force


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _request(
    law_state: NDArray[np.float64],
    law_input: NDArray[np.float64],
    a: int,
    x: NDArray[np.float64],
    U: NDArray[np.float64],
    r: int,
    k: int,
) -> float:  # pragma: no cover
    # The force machine a's law asks for: law_state[a] . x + law_input[a] .
    # (inputs at k), indexed in place (a slice per step costs more than the sum).
    acc = 0.0
    for j in range(x.size):
        acc += law_state[a, j] * x[j]
    for j in range(U.shape[2]):
        acc += law_input[a, j] * U[r, k, j]
    return acc


@numba.njit(cache=True, nogil=True, error_model="numpy")
def nonlinear_states(
    Phi: NDArray[np.float64],
    G_u: NDArray[np.float64],
    G_d: NDArray[np.float64],
    U: NDArray[np.float64],
    foh: bool,
    x0: NDArray[np.float64],
    device: NDArray[np.int64],
    record: NDArray[np.int64],
    law_state: NDArray[np.float64],
    law_input: NDArray[np.float64],
    v_eq: NDArray[np.int64],
    force_limit: float,
    power_limit: float,
    coulomb: float,
    coulomb_speed: float,
    X: NDArray[np.float64],
    inputs: NDArray[np.float64],
    slopes: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """Step the plant with the nonlinear machine forces and frictions.

    The plant has ``q = e + 2 m`` input columns for ``m`` machines: ``e``
    external records (speeds), then for machine ``a`` its force (column
    ``e + 2a``) and its friction (``e + 2a + 1``). At each sample machine
    ``a``'s force is ``limited(law_state[a] . x + law_input[a] . U_k)`` (the
    law: ``F_cmd - c_a v`` for an absorber, any linear law of a vehicle's
    states), with the power limit on ``|F v_eq|``, ``v_eq`` being state
    ``v_eq[a]``; its friction is ``-coulomb tanh(v_eq / coulomb_speed)``.
    Over a step both are held linearly between their values at the start and
    at the end; the end value comes from a predictor step with them held
    constant, the state from the corrector step with them held linearly
    (second order in the step). The inputs and slopes actually used are
    written to ``inputs`` and ``slopes`` for the exact energy accounting.
    """
    n = Phi.shape[1]
    steps = U.shape[1]
    q = U.shape[2]
    m = v_eq.size
    e = q - 2 * m
    x = np.empty(n)
    guess = np.empty(n)
    u = np.empty(q)
    d = np.empty(q)
    for b in range(X.shape[0]):
        dv = device[b]
        r = record[b]
        # This row's device, as 2-D views taken once (not per step).
        P, Gu, Gd = Phi[dv], G_u[dv], G_d[dv]
        laws, law_inputs = law_state[dv], law_input[dv]
        for i in range(n):
            x[i] = x0[b, i]
        for k in range(steps):
            for j in range(e):
                u[j] = U[r, k, j]
            for a in range(m):
                request = _request(laws, law_inputs, a, x, U, r, k)
                speed = x[v_eq[a]]
                u[e + 2 * a] = _limited(request, speed, force_limit, power_limit)
                u[e + 2 * a + 1] = -coulomb * np.tanh(speed / coulomb_speed)
            for i in range(n):
                X[b, k, i] = x[i]
            for j in range(q):
                inputs[b, k, j] = u[j]
                slopes[b, k, j] = 0.0
            if k == steps - 1:
                break
            for j in range(e):
                d[j] = U[r, k + 1, j] - u[j] if foh else 0.0
            for j in range(e, q):
                d[j] = 0.0
            for stage in range(2):  # predictor, then corrector
                for i in range(n):
                    acc = 0.0
                    for j in range(n):
                        acc += P[i, j] * x[j]
                    for j in range(q):
                        acc += Gu[i, j] * u[j] + Gd[i, j] * d[j]
                    guess[i] = acc
                if stage == 0:
                    for a in range(m):
                        request = _request(laws, law_inputs, a, guess, U, r, k + 1)
                        speed = guess[v_eq[a]]
                        force = _limited(request, speed, force_limit, power_limit)
                        d[e + 2 * a] = force - u[e + 2 * a]
                        d[e + 2 * a + 1] = (
                            -coulomb * np.tanh(speed / coulomb_speed) - u[e + 2 * a + 1]
                        )
            for j in range(q):
                slopes[b, k, j] = d[j]
            for i in range(n):
                x[i] = guess[i]


@numba.njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def linear_outputs(
    Phi: NDArray[np.float64],
    g_u: NDArray[np.float64],
    g_d: NDArray[np.float64],
    C: NDArray[np.float64],
    d: NDArray[np.float64],
    V: NDArray[np.float64],
    foh: bool,
    x0: NDArray[np.float64],
    device: NDArray[np.int64],
    record: NDArray[np.int64],
    Y: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """``Y[b, o, k] = C[o] x_k + d[o] v_k`` for a plant driven by the speed alone.

    The lean path of :func:`linear_states`: the single input column ``g_u``,
    ``g_d`` of the speed record ``V[r]`` (shape ``(K,)``), and only the
    requested output rows are written, batch rows in parallel; two-state
    plants (an ideal force source) take an unrolled loop.
    """
    n = Phi.shape[1]
    steps = V.shape[1]
    outputs = C.shape[1]
    for b in numba.prange(Y.shape[0]):
        dv = device[b]
        r = record[b]
        if n == 2:
            p00, p01, p10, p11 = Phi[dv, 0, 0], Phi[dv, 0, 1], Phi[dv, 1, 0], Phi[dv, 1, 1]
            u0, u1, e0, e1 = g_u[dv, 0], g_u[dv, 1], g_d[dv, 0], g_d[dv, 1]
            a, c = x0[b, 0], x0[b, 1]
            c0, c1, dd = C[dv, 0, 0], C[dv, 0, 1], d[dv, 0]
            for k in range(steps):
                v = V[r, k]
                Y[b, 0, k] = c0 * a + c1 * c + dd * v
                for o in range(1, outputs):
                    Y[b, o, k] = C[dv, o, 0] * a + C[dv, o, 1] * c + d[dv, o] * v
                if k < steps - 1:
                    slope = V[r, k + 1] - v if foh else 0.0
                    a, c = (
                        p00 * a + p01 * c + u0 * v + e0 * slope,
                        p10 * a + p11 * c + u1 * v + e1 * slope,
                    )
        else:
            x = x0[b].copy()
            new = np.empty(n)
            for k in range(steps):
                v = V[r, k]
                for o in range(outputs):
                    acc = d[dv, o] * v
                    for j in range(n):
                        acc += C[dv, o, j] * x[j]
                    Y[b, o, k] = acc
                if k < steps - 1:
                    slope = V[r, k + 1] - v if foh else 0.0
                    for i in range(n):
                        acc = g_u[dv, i] * v + g_d[dv, i] * slope
                        for j in range(n):
                            acc += Phi[dv, i, j] * x[j]
                        new[i] = acc
                    x[:] = new


@numba.njit(cache=True, nogil=True)
def first_irregular_sample(time: NDArray[np.float64], tolerance: float) -> int:  # pragma: no cover
    """Index of the first sample that is not finite or breaks the uniform step, else -1.

    The step is ``time[1] - time[0]``; sample ``k`` breaks it when
    ``|time[k] - time[k-1] - step| > tolerance * step``. One pass, no
    temporary arrays (a record may hold 1e7 samples).
    """
    step = time[1] - time[0]
    for k in range(time.size):
        if not np.isfinite(time[k]):
            return k
        if k > 0 and not np.abs(time[k] - time[k - 1] - step) <= tolerance * step:
            return k
    return -1


# --- stationary covariance of a batch of loops --------------------------------


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _balance(
    A: NDArray[np.float64], At: NDArray[np.float64], d: NDArray[np.float64], f: NDArray[np.float64]
) -> None:  # pragma: no cover - compiled
    # Diagonal balancing: At = D^-1 A D with off-diagonal row and column
    # norms brought together. The absorber's states and the vehicle's differ
    # by many decades, which the elimination below would not survive
    # unscaled. Each sweep scales every state at once by (row/column)^(1/4)
    # (Osborne's factor, all states together so that the roots pipeline).
    n = A.shape[0]
    for i in range(n):
        d[i] = 1.0
        for j in range(n):
            At[i, j] = A[i, j]
    for _ in range(3):
        for i in range(n):
            rows = 0.0
            columns = 0.0
            for j in range(n):
                if j != i:
                    columns += At[j, i] * At[j, i]
                    rows += At[i, j] * At[i, j]
            f[i] = np.sqrt(np.sqrt(rows / columns)) if rows > 0.0 and columns > 0.0 else 1.0
        for i in range(n):
            d[i] *= f[i]
            inverse = 1.0 / f[i]
            for j in range(n):
                At[i, j] *= inverse * f[j]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _lyapunov(
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    intensity: float,
    packed: NDArray[np.int64],
    M: NDArray[np.float64],
    rhs: NDArray[np.float64],
    P: NDArray[np.float64],
    P_identity: NDArray[np.float64],
) -> bool:  # pragma: no cover - compiled
    # A P + P A^T = -R as n(n+1)/2 equations in the upper triangle of P
    # (packed[i, j]: the unknown P_ij = P_ji), for R = intensity b b^T and
    # for R = I (the stability certificate), by Gaussian elimination with
    # partial pivoting. False when singular.
    n = A.shape[0]
    m = n * (n + 1) // 2
    M[:, :] = 0.0
    row = 0
    for i in range(n):
        for j in range(i, n):
            # (A P)_ij = sum_k A_ik P_kj and (P A^T)_ij = sum_k P_ik A_jk.
            for k in range(n):
                M[row, packed[k, j]] += A[i, k]
                M[row, packed[i, k]] += A[j, k]
            rhs[row, 0] = -intensity * b[i] * b[j]
            rhs[row, 1] = -1.0 if i == j else 0.0
            row += 1
    for col in range(m):
        pivot = col
        best = np.abs(M[col, col])
        for r in range(col + 1, m):
            size = np.abs(M[r, col])
            if size > best:
                best = size
                pivot = r
        if not best > 0.0:
            return False
        if pivot != col:
            for c in range(col, m):
                M[col, c], M[pivot, c] = M[pivot, c], M[col, c]
            rhs[col, 0], rhs[pivot, 0] = rhs[pivot, 0], rhs[col, 0]
            rhs[col, 1], rhs[pivot, 1] = rhs[pivot, 1], rhs[col, 1]
        inverse = 1.0 / M[col, col]
        for r in range(col + 1, m):
            factor = M[r, col] * inverse
            if factor != 0.0:  # the vehicle's kinematic rows leave many zeros
                for c in range(col + 1, m):
                    M[r, c] -= factor * M[col, c]
                rhs[r, 0] -= factor * rhs[col, 0]
                rhs[r, 1] -= factor * rhs[col, 1]
    for col in range(m - 1, -1, -1):
        first = rhs[col, 0]
        second = rhs[col, 1]
        for c in range(col + 1, m):
            first -= M[col, c] * rhs[c, 0]
            second -= M[col, c] * rhs[c, 1]
        inverse = 1.0 / M[col, col]
        rhs[col, 0] = first * inverse
        rhs[col, 1] = second * inverse
    for i in range(n):
        for j in range(n):
            P[i, j] = rhs[packed[i, j], 0]
            P_identity[i, j] = rhs[packed[i, j], 1]
    return True


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _positive_definite(P: NDArray[np.float64], L: NDArray[np.float64]) -> bool:  # pragma: no cover
    # Cholesky: succeeds exactly when P is positive definite.
    n = P.shape[0]
    for j in range(n):
        pivot = P[j, j]
        for k in range(j):
            pivot -= L[j, k] * L[j, k]
        if not pivot > 0.0:
            return False
        L[j, j] = np.sqrt(pivot)
        for i in range(j + 1, n):
            total = P[i, j]
            for k in range(j):
                total -= L[i, k] * L[j, k]
            L[i, j] = total / L[j, j]
    return True


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _hessenberg(
    H: NDArray[np.float64], Q: NDArray[np.float64], v: NDArray[np.float64]
) -> None:  # pragma: no cover - compiled
    # H <- Q^T H Q upper Hessenberg by Householder reflections, Q accumulated.
    n = H.shape[0]
    Q[:, :] = 0.0
    for i in range(n):
        Q[i, i] = 1.0
    for k in range(n - 2):
        norm = 0.0
        for i in range(k + 1, n):
            v[i] = H[i, k]
            norm += v[i] * v[i]
        norm = np.sqrt(norm)
        if norm == 0.0:
            continue
        v[k + 1] += np.copysign(norm, v[k + 1])
        vv = 0.0
        for i in range(k + 1, n):
            vv += v[i] * v[i]
        beta = 2.0 / vv
        for j in range(n):  # rows k+1.. of H: H -= beta v (v^T H)
            total = 0.0
            for i in range(k + 1, n):
                total += v[i] * H[i, j]
            total *= beta
            for i in range(k + 1, n):
                H[i, j] -= total * v[i]
        for i in range(n):  # columns k+1.. of H and Q: X -= beta (X v) v^T
            total = 0.0
            other = 0.0
            for j in range(k + 1, n):
                total += H[i, j] * v[j]
                other += Q[i, j] * v[j]
            total *= beta
            other *= beta
            for j in range(k + 1, n):
                H[i, j] -= total * v[j]
                Q[i, j] -= other * v[j]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _reciprocal(z: complex) -> complex:  # pragma: no cover - compiled
    # 1/z with one real division (the pivots here are never tiny).
    scale = 1.0 / (z.real * z.real + z.imag * z.imag)
    return complex(z.real * scale, -z.imag * scale)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _resolvent(
    H: NDArray[np.float64],
    mu: complex,
    c: NDArray[np.float64],
    u: NDArray[np.float64],
    M: NDArray[np.complex128],
    x: NDArray[np.complex128],
) -> complex:  # pragma: no cover - compiled
    # c^T (mu I + H)^-1 u for upper Hessenberg H: elimination of the one
    # subdiagonal with partial pivoting between neighbouring rows, O(n^2).
    n = H.shape[0]
    for i in range(n):
        for j in range(n):
            M[i, j] = H[i, j]
        M[i, i] += mu
        x[i] = u[i]
    for col in range(n - 1):
        below, here = M[col + 1, col], M[col, col]
        # |re| + |im| orders the pivots well enough and needs no square root.
        if abs(below.real) + abs(below.imag) > abs(here.real) + abs(here.imag):
            for j in range(col, n):
                M[col, j], M[col + 1, j] = M[col + 1, j], M[col, j]
            x[col], x[col + 1] = x[col + 1], x[col]
        factor = M[col + 1, col] * _reciprocal(M[col, col])
        for j in range(col + 1, n):
            M[col + 1, j] -= factor * M[col, j]
        x[col + 1] -= factor * x[col]
    total = 0j
    for i in range(n - 1, -1, -1):
        value = x[i]
        for j in range(i + 1, n):
            value -= M[i, j] * x[j]
        x[i] = value * _reciprocal(M[i, i])
        total += c[i] * x[i]
    return total


@numba.njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def stationary_moments(
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    intensity: float,
    c: NDArray[np.float64],
    modes: NDArray[np.complex128],
    kappa: NDArray[np.complex128],
    direct: NDArray[np.float64],
    chunks: int,
    P_out: NDArray[np.float64],
    weighted: NDArray[np.float64],
    stable: NDArray[np.bool_],
) -> None:  # pragma: no cover - compiled
    """Stationary covariance of ``x' = A_k x + b_k w`` for white ``w``, design by design.

    For each design ``k`` the covariance ``P_out[k]`` solves
    ``A P + P A^T + intensity b b^T = 0``, and for each weighting ``w`` of
    the output ``y = c_k x`` (``b`` and ``c`` have a leading axis of the
    batch or of 1, shared),
    ``weighted[k, w] = direct_w y P y^T + 2 Re sum_r kappa[w, r]
    y (modes_r I + A)^-1 P y^T`` is the weighted output's variance (the
    constants of the fixed filters, see
    :func:`emdamper.ride_metrics._filter_constants`). The loop is stable
    exactly when ``A P_I + P_I A^T + I = 0`` has a positive definite
    solution (Lyapunov's theorem); unstable designs get NaN. The designs are
    split into ``chunks`` pieces run in parallel, each with its own scratch
    arrays.
    """
    N, n = A.shape[0], A.shape[1]
    m = n * (n + 1) // 2
    for chunk in numba.prange(chunks):
        M = np.empty((m, m))
        rhs = np.empty((m, 2))
        packed = np.empty((n, n), dtype=np.int64)
        for i in range(n):
            for j in range(n):
                lo, hi = min(i, j), max(i, j)
                packed[i, j] = lo * n - lo * (lo - 1) // 2 + hi - lo
        P = np.empty((n, n))
        P_identity = np.empty((n, n))
        L = np.empty((n, n))
        At = np.empty((n, n))
        H = np.empty((n, n))
        Q = np.empty((n, n))
        bt = np.empty(n)
        d = np.empty(n)
        y = np.empty(n)
        u = np.empty(n)
        yh = np.empty(n)
        uh = np.empty(n)
        scratch = np.empty(n)
        Mc = np.empty((n, n), dtype=np.complex128)
        xc = np.empty(n, dtype=np.complex128)
        resolvents = np.empty(modes.size, dtype=np.complex128)
        for k in range(chunk * N // chunks, (chunk + 1) * N // chunks):
            # Balanced coordinates x = D x~ (At = D^-1 A D), where the
            # Lyapunov equations are solved: At keeps A's zeros.
            _balance(A[k], At, d, scratch)
            kb = k if b.shape[0] > 1 else 0
            for i in range(n):
                bt[i] = b[kb, i] / d[i]
            ok = _lyapunov(At, bt, intensity, packed, M, rhs, P, P_identity)
            stable[k] = ok and _positive_definite(P_identity, L)
            if not stable[k]:
                P_out[k] = np.nan
                weighted[k, :] = np.nan
                continue
            base = 0.0
            kc = k if c.shape[0] > 1 else 0
            for i in range(n):
                y[i] = c[kc, i] * d[i]
            for i in range(n):
                total = 0.0
                for j in range(n):
                    P_out[k, i, j] = d[i] * P[i, j] * d[j]
                    total += P[i, j] * y[j]
                u[i] = total
                base += y[i] * total
            # y (mu I + At)^-1 u = (y Q) (mu I + H)^-1 (Q^T u) with the
            # Hessenberg form H = Q^T At Q: each resolvent is then O(n^2).
            H[:, :] = At
            _hessenberg(H, Q, scratch)
            for j in range(n):
                yh[j] = 0.0
                uh[j] = 0.0
                for i in range(n):
                    yh[j] += y[i] * Q[i, j]
                    uh[j] += Q[i, j] * u[i]
            for r in range(modes.size):
                resolvents[r] = _resolvent(H, modes[r], yh, uh, Mc, xc)
            for w in range(kappa.shape[0]):
                total = direct[w] * base
                for r in range(modes.size):
                    total += 2.0 * (kappa[w, r] * resolvents[r]).real
                weighted[k, w] = total


@numba.njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def bilinear(
    a: NDArray[np.float64], P: NDArray[np.float64], b: NDArray[np.float64], out: NDArray[np.float64]
) -> None:  # pragma: no cover - compiled
    """``out[k] = a[k] P[k] b[k]^T`` over a batch; ``a`` and ``b`` may be broadcast views."""
    n = P.shape[1]
    for k in numba.prange(P.shape[0]):
        total = 0.0
        for i in range(n):
            row = 0.0
            for j in range(n):
                row += P[k, i, j] * b[k, j]
            total += a[k, i] * row
        out[k] = total
