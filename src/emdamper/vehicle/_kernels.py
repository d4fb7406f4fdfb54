"""Compiled loops (numba) of the vehicle: the stationary covariance of a batch of loops.

Imported lazily by the metrics, so importing the wing does not pay for
numba's start-up; cached on disk after the first compilation.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from emdamper._jit import parallel

__all__ = ["stationary_moments"]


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


# Parallel from about 10 ms of work: each design solves a packed system of
# m = n (n + 1) / 2 unknowns (about m^3 operations); a row of prange is one
# of the ``chunks`` pieces of the batch.
@parallel(
    rows=lambda a: a[7],
    work=lambda a: a[0].shape[0] * (a[0].shape[1] * (a[0].shape[1] + 1) // 2) ** 3,
    minimum=15_000_000,
)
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
    :func:`emdamper.vehicle.metrics._filter_constants`). The loop is stable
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
