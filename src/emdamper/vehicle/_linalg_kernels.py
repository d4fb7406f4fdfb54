"""Compiled dense linear algebra for the vehicle's small loops (numba).

A quarter car's loop has six to a dozen states; LAPACK's blocked routines
spend more on their set-up than on such a matrix. These unblocked kernels
(balancing, Householder's Hessenberg form, Francis' QR for the eigenvalues,
Hessenberg and general solves) run inside the batch kernels of
:mod:`emdamper.vehicle._kernels`, design by design.

numba links these into the kernels that call them and keys its disk cache
on the caller's file alone: after editing this file, delete the vehicle's
``__pycache__/*.nbi`` and ``*.nbc`` (an installed release has fresh files
and no such stale cache).
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "balance",
    "eigenvalues",
    "hessenberg",
    "hessenberg_solve",
    "positive_definite",
    "reciprocal",
    "resolvent",
    "solve",
]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def balance(
    A: NDArray[np.float64], At: NDArray[np.float64], d: NDArray[np.float64], f: NDArray[np.float64]
) -> None:  # pragma: no cover - compiled
    # Diagonal balancing, At = D^-1 A D, as LAPACK's gebal does it: each
    # state in turn is scaled by the power of two that brings its
    # off-diagonal column and row norms within a factor of two of each
    # other, sweep after sweep until no scaling cuts their sum by 5 %. The
    # absorber's states and the vehicle's differ by many decades (a
    # stiffness of 1e11 N/m against a body of 300 kg), which neither the
    # elimination nor the QR iteration would survive unscaled; powers of
    # two scale without rounding. ``f`` is unused scratch.
    n = A.shape[0]
    for i in range(n):
        d[i] = 1.0
        f[i] = 0.0
        for j in range(n):
            At[i, j] = A[i, j]
    for _ in range(100):
        changed = False
        for i in range(n):
            column = 0.0
            row = 0.0
            for j in range(n):
                if j != i:
                    column += At[j, i] * At[j, i]
                    row += At[i, j] * At[i, j]
            column = np.sqrt(column)
            row = np.sqrt(row)
            if column == 0.0 or row == 0.0:
                continue
            total = column + row
            factor = 1.0
            while column < 0.5 * row:
                factor *= 2.0
                column *= 2.0
                row *= 0.5
            while column >= 2.0 * row:
                factor *= 0.5
                column *= 0.5
                row *= 2.0
            if column + row >= 0.95 * total:
                continue
            changed = True
            d[i] *= factor
            inverse = 1.0 / factor
            for j in range(n):
                At[i, j] *= inverse
                At[j, i] *= factor
        if not changed:
            break


@numba.njit(cache=True, nogil=True, error_model="numpy")
def positive_definite(P: NDArray[np.float64], L: NDArray[np.float64]) -> bool:  # pragma: no cover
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
def hessenberg(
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
def reciprocal(z: complex) -> complex:  # pragma: no cover - compiled
    # 1/z with one real division (the pivots here are never tiny).
    scale = 1.0 / (z.real * z.real + z.imag * z.imag)
    return complex(z.real * scale, -z.imag * scale)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def hessenberg_solve(
    H: NDArray[np.float64],
    mu: complex,
    floor: float,
    M: NDArray[np.complex128],
    x: NDArray[np.complex128],
) -> None:  # pragma: no cover - compiled
    # x <- (mu I + H)^-1 x for upper Hessenberg H: elimination of the one
    # subdiagonal with partial pivoting between neighbouring rows, O(n^2).
    # A pivot smaller than ``floor`` (|re| + |im|) is raised to it: inverse
    # iteration solves with a matrix singular to rounding on purpose.
    n = H.shape[0]
    for i in range(n):
        for j in range(n):
            M[i, j] = H[i, j]
        M[i, i] += mu
    for col in range(n - 1):
        below, here = M[col + 1, col], M[col, col]
        # |re| + |im| orders the pivots well enough and needs no square root.
        if abs(below.real) + abs(below.imag) > abs(here.real) + abs(here.imag):
            for j in range(col, n):
                M[col, j], M[col + 1, j] = M[col + 1, j], M[col, j]
            x[col], x[col + 1] = x[col + 1], x[col]
        if abs(M[col, col].real) + abs(M[col, col].imag) < floor:
            M[col, col] = floor
        factor = M[col + 1, col] * reciprocal(M[col, col])
        for j in range(col + 1, n):
            M[col + 1, j] -= factor * M[col, j]
        x[col + 1] -= factor * x[col]
    if abs(M[n - 1, n - 1].real) + abs(M[n - 1, n - 1].imag) < floor:
        M[n - 1, n - 1] = floor
    for i in range(n - 1, -1, -1):
        value = x[i]
        for j in range(i + 1, n):
            value -= M[i, j] * x[j]
        x[i] = value * reciprocal(M[i, i])


@numba.njit(cache=True, nogil=True, error_model="numpy")
def resolvent(
    H: NDArray[np.float64],
    mu: complex,
    c: NDArray[np.float64],
    u: NDArray[np.float64],
    M: NDArray[np.complex128],
    x: NDArray[np.complex128],
) -> complex:  # pragma: no cover - compiled
    # c^T (mu I + H)^-1 u for upper Hessenberg H.
    n = H.shape[0]
    for i in range(n):
        x[i] = u[i]
    hessenberg_solve(H, mu, 0.0, M, x)
    total = 0j
    for i in range(n):
        total += c[i] * x[i]
    return total


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _negligible(H: NDArray[np.float64], k: int, norm: float) -> bool:  # pragma: no cover
    # Whether the subdiagonal H[k, k-1] can be set to zero: small against
    # its diagonal neighbours, and (Ahues and Tisseur's test, as in LAPACK's
    # lahqr) small enough that the eigenvalues of the 2x2 block around it
    # move by a rounding error relative to their own size, not the matrix's.
    # The plain first test alone loses the small modes of a loop whose
    # stiff modes are ten thousand times faster.
    eps = 2.220446049250313e-16  # the doubles' epsilon and smallest normal,
    tiny = 2.2250738585072014e-308 * (H.shape[0] / eps)  # literal: no call per test
    below = abs(H[k, k - 1])
    if below <= tiny:
        return True
    scale = abs(H[k - 1, k - 1]) + abs(H[k, k])
    if scale == 0.0:
        scale = norm
    if below > eps * scale:
        return False
    above = abs(H[k - 1, k])
    ab, ba = max(below, above), min(below, above)
    difference = abs(H[k - 1, k - 1] - H[k, k])
    aa, bb = max(abs(H[k, k]), difference), min(abs(H[k, k]), difference)
    s = aa + ab
    return bool(ba * (ab / s) <= max(tiny, eps * (bb * (aa / s))))


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _bulge_start(
    H: NDArray[np.float64], first: int, last: int, x: float, y: float, w: float
) -> tuple[int, float, float, float]:  # pragma: no cover - compiled
    # The first column (p, q, r) of (H - s1)(H - s2) for the shifts s1, s2,
    # the eigenvalues of the trailing 2x2 (x, y on its diagonal, w the
    # product of its off-diagonals); the sweep starts at the row m above
    # ``first`` where two consecutive subdiagonals are small enough.
    m = last - 2
    while True:
        z = H[m, m]
        r = x - z
        s = y - z
        p = (r * s - w) / H[m + 1, m] + H[m, m + 1]
        q = H[m + 1, m + 1] - z - r - s
        r = H[m + 2, m + 1]
        s = abs(p) + abs(q) + abs(r)
        p /= s
        q /= s
        r /= s
        if m == first:
            break
        u = abs(H[m, m - 1]) * (abs(q) + abs(r))
        v = abs(p) * (abs(H[m - 1, m - 1]) + abs(z) + abs(H[m + 1, m + 1]))
        if u + v == v:
            break
        m -= 1
    return m, p, q, r


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _chase(
    H: NDArray[np.float64], first: int, last: int, m: int, p: float, q: float, r: float
) -> None:  # pragma: no cover - compiled
    # One double-shift sweep over the block [first, last] from row m: the
    # bulge that (p, q, r) starts is chased down with 3-row reflections.
    for i in range(m + 2, last + 1):
        H[i, i - 2] = 0.0
        if i != m + 2:
            H[i, i - 3] = 0.0
    x = 0.0
    for k in range(m, last):
        if k != m:
            p = H[k, k - 1]
            q = H[k + 1, k - 1]
            r = H[k + 2, k - 1] if k != last - 1 else 0.0
            x = abs(p) + abs(q) + abs(r)
            if x != 0.0:
                p /= x
                q /= x
                r /= x
        s = np.copysign(np.sqrt(p * p + q * q + r * r), p)
        if s == 0.0:
            continue
        if k == m:
            if first != m:
                H[k, k - 1] = -H[k, k - 1]
        else:
            H[k, k - 1] = -s * x
        p += s
        x = p / s
        y = q / s
        z = r / s
        q /= p
        r /= p
        for j in range(k, last + 1):  # from the left
            p = H[k, j] + q * H[k + 1, j]
            if k != last - 1:
                p += r * H[k + 2, j]
                H[k + 2, j] -= p * z
            H[k + 1, j] -= p * y
            H[k, j] -= p * x
        for i in range(first, min(last, k + 3) + 1):  # from the right
            p = x * H[i, k] + y * H[i, k + 1]
            if k != last - 1:
                p += z * H[i, k + 2]
                H[i, k + 2] -= p * r
            H[i, k + 1] -= p * q
            H[i, k] -= p


@numba.njit(cache=True, nogil=True, error_model="numpy")
def eigenvalues(
    H: NDArray[np.float64], re: NDArray[np.float64], im: NDArray[np.float64]
) -> bool:  # pragma: no cover - compiled
    # The eigenvalues of an upper Hessenberg H (overwritten) by Francis'
    # implicitly double-shifted QR iteration: the trailing active block
    # [first, last] is swept with a 3-element Householder bulge until a
    # subdiagonal entry is negligible, then a 1x1 or 2x2 block is deflated.
    # Exceptional shifts at iterations 10 and 20 break the rare cycles.
    # False when a block takes more than 30 sweeps per eigenvalue.
    n = H.shape[0]
    norm = 0.0
    for i in range(n):
        for j in range(max(i - 1, 0), n):
            norm += abs(H[i, j])
    last = n - 1
    shift = 0.0  # the exceptional shifts, accumulated
    sweeps = 0
    while last >= 0:
        # The lowest first whose block [first, last] has no negligible subdiagonal.
        first = last
        while first > 0:
            if _negligible(H, first, norm):
                H[first, first - 1] = 0.0
                break
            first -= 1
        x = H[last, last]
        if first == last:  # a real eigenvalue deflates
            re[last] = x + shift
            im[last] = 0.0
            last -= 1
            sweeps = 0
            continue
        y = H[last - 1, last - 1]
        w = H[last, last - 1] * H[last - 1, last]
        if first == last - 1:  # a 2x2 block deflates: its two eigenvalues
            p = 0.5 * (y - x)
            q = p * p + w
            z = np.sqrt(abs(q))
            x += shift
            if q >= 0.0:  # real, the larger first to avoid cancellation
                z = p + np.copysign(z, p)
                re[last - 1] = x + z
                re[last] = x - w / z if z != 0.0 else x + z
                im[last - 1] = 0.0
                im[last] = 0.0
            else:  # a complex pair
                re[last - 1] = x + p
                re[last] = x + p
                im[last - 1] = z
                im[last] = -z
            last -= 2
            sweeps = 0
            continue
        if sweeps == 30:
            return False
        if sweeps == 10 or sweeps == 20:
            shift += x
            for i in range(last + 1):
                H[i, i] -= x
            scale = abs(H[last, last - 1]) + abs(H[last - 1, last - 2])
            x = 0.75 * scale
            y = x
            w = -0.4375 * scale * scale
        sweeps += 1
        m, p, q, r = _bulge_start(H, first, last, x, y, w)
        _chase(H, first, last, m, p, q, r)
    return True


@numba.njit(cache=True, nogil=True, error_model="numpy")
def solve(M: NDArray[Any], X: NDArray[Any]) -> bool:  # pragma: no cover - compiled
    # X <- M^-1 X (columns of right-hand sides) by Gaussian elimination with
    # partial pivoting, M overwritten; real or complex (numba compiles each).
    # The pivot's size is |re| + |im|; False when a column has no pivot.
    n, k = M.shape[0], X.shape[1]
    for col in range(n):
        pivot = col
        best = abs(M[col, col].real) + abs(M[col, col].imag)
        for r in range(col + 1, n):
            size = abs(M[r, col].real) + abs(M[r, col].imag)
            if size > best:
                best = size
                pivot = r
        if not best > 0.0:
            return False
        if pivot != col:
            for c in range(col, n):
                M[col, c], M[pivot, c] = M[pivot, c], M[col, c]
            for j in range(k):
                X[col, j], X[pivot, j] = X[pivot, j], X[col, j]
        inverse = 1.0 / M[col, col]
        for r in range(col + 1, n):
            factor = M[r, col] * inverse
            if factor != 0.0:  # a structured matrix (a vehicle's kinematic rows) has many zeros
                for c in range(col + 1, n):
                    M[r, c] -= factor * M[col, c]
                for j in range(k):
                    X[r, j] -= factor * X[col, j]
    for col in range(n - 1, -1, -1):
        inverse = 1.0 / M[col, col]
        for j in range(k):
            value = X[col, j]
            for c in range(col + 1, n):
                value -= M[col, c] * X[c, j]
            X[col, j] = value * inverse
    return True
