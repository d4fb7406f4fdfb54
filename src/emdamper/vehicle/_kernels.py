"""Compiled loops (numba) of the vehicle: the stationary covariance of a batch of loops.

Imported lazily by the metrics, so importing the wing does not pay for
numba's start-up; cached on disk after the first compilation.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from emdamper._jit import parallel
from emdamper.vehicle._linalg_kernels import (
    balance,
    eigenvalues,
    hessenberg,
    hessenberg_solve,
    positive_definite,
    reciprocal,
    resolvent,
    solve,
)

__all__ = [
    "chunks",
    "modes",
    "pair_forms",
    "product_residues",
    "quotient_sums",
    "stationary_moments",
]


def chunks(count: int) -> int:
    """The pieces a batch of ``count`` designs is cut into for numba's threads.

    Parameters
    ----------
    count : int
        The designs.

    Returns
    -------
    int
        One for one design, otherwise eight a thread (fewer for a small batch).

    """
    return 1 if count == 1 else max(1, min(count, 8 * numba.get_num_threads()))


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
    # partial pivoting (both right-hand sides at once). False when singular.
    n = A.shape[0]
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
    if not solve(M, rhs):
        return False
    for i in range(n):
        for j in range(n):
            P[i, j] = rhs[packed[i, j], 0]
            P_identity[i, j] = rhs[packed[i, j], 1]
    return True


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
            balance(A[k], At, d, scratch)
            kb = k if b.shape[0] > 1 else 0
            for i in range(n):
                bt[i] = b[kb, i] / d[i]
            ok = _lyapunov(At, bt, intensity, packed, M, rhs, P, P_identity)
            stable[k] = ok and positive_definite(P_identity, L)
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
            hessenberg(H, Q, scratch)
            for j in range(n):
                yh[j] = 0.0
                uh[j] = 0.0
                for i in range(n):
                    yh[j] += y[i] * Q[i, j]
                    uh[j] += Q[i, j] * u[i]
            for r in range(modes.size):
                resolvents[r] = resolvent(H, modes[r], yh, uh, Mc, xc)
            for w in range(kappa.shape[0]):
                total = direct[w] * base
                for r in range(modes.size):
                    total += 2.0 * (kappa[w, r] * resolvents[r]).real
                weighted[k, w] = total


# Parallel from about 1 ms of work: a design costs about n^3 operations a
# few dozen times over (the QR sweeps, one solve per eigenvector).
@parallel(
    rows=lambda a: a[2],
    work=lambda a: a[0].shape[0] * 30 * a[0].shape[1] ** 3,
    minimum=5_000_000,
)
def modes(
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    chunks: int,
    poles: NDArray[np.complex128],
    V: NDArray[np.complex128],
    coefficients: NDArray[np.complex128],
    found: NDArray[np.bool_],
) -> None:  # pragma: no cover - compiled
    """The modal form of each design's loop: ``A = V diag(poles) V^-1`` and ``V^-1 b``.

    ``A`` is balanced (``D^-1 A D``) and brought to Hessenberg form
    (``Q^T . Q``); Francis' QR gives the eigenvalues, inverse iteration on
    the Hessenberg form each eigenvector (a conjugate pair's second vector
    is the first's conjugate), and ``V = D Q Y``. The vectors' scale is
    arbitrary; ``V[:, :, r] * coefficients[:, r]`` is not. ``found[k]`` is
    False where the iteration did not converge or ``V`` is singular (a
    defective loop); those rows are NaN. The designs (``b`` has a leading
    axis of the batch or of 1, shared) are split into ``chunks`` pieces run
    in parallel.
    """
    N, n = A.shape[0], A.shape[1]
    eps = 2.220446049250313e-16
    for chunk in numba.prange(chunks):
        At = np.empty((n, n))
        H = np.empty((n, n))
        Q = np.empty((n, n))
        d = np.empty(n)
        scratch = np.empty(n)
        re = np.empty(n)
        im = np.empty(n)
        M = np.empty((n, n), dtype=np.complex128)
        Y = np.empty((n, n), dtype=np.complex128)
        x = np.empty(n, dtype=np.complex128)
        for k in range(chunk * N // chunks, (chunk + 1) * N // chunks):
            balance(A[k], At, d, scratch)
            hessenberg(At, Q, scratch)
            H[:, :] = At
            found[k] = eigenvalues(H, re, im)
            norm = 0.0
            for i in range(n):
                for j in range(n):
                    norm = max(norm, abs(At[i, j]))
            floor = eps * max(norm, 1e-300)
            r = 0
            while found[k] and r < n:
                lam = complex(re[r], im[r])
                # One step of inverse iteration from a fixed start: with lam
                # right to rounding it multiplies the wanted vector by about
                # 1 / eps against the others (the vector's scale is free).
                for i in range(n):
                    x[i] = 1.0 + 0.1 * i / n
                hessenberg_solve(At, -lam, floor, M, x)
                for i in range(n):
                    Y[i, r] = x[i]
                if im[r] != 0.0 and r + 1 < n:
                    for i in range(n):
                        Y[i, r + 1] = x[i].conjugate()
                    poles[k, r] = lam
                    poles[k, r + 1] = lam.conjugate()
                    r += 2
                else:
                    poles[k, r] = lam
                    r += 1
            kb = k if b.shape[0] > 1 else 0
            for i in range(n):
                total = 0.0
                for j in range(n):
                    total += Q[j, i] * b[kb, j] / d[j]
                x[i] = total
            for i in range(n):
                for j in range(n):
                    M[i, j] = Y[i, j]
            if found[k]:
                found[k] = solve(M, x.reshape(n, 1))
            if not found[k]:
                poles[k] = np.nan
                V[k] = np.nan
                coefficients[k] = np.nan
                continue
            for i in range(n):
                coefficients[k, i] = x[i]
                for j in range(n):
                    entry = 0j
                    for m in range(n):
                        entry += Q[i, m] * Y[m, j]
                    V[k, i, j] = d[i] * entry


# Parallel from about 5 ms of work: a design costs n^2 complex divisions
# and m^2 n^2 multiply-adds.
@parallel(
    rows=lambda a: a[3],
    work=lambda a: a[0].shape[0] * (a[0].shape[1] ** 2 + 1) * a[0].shape[2] ** 2,
    minimum=5_000_000,
)
def pair_forms(
    X: NDArray[np.complex128],
    poles: NDArray[np.complex128],
    L: NDArray[np.complex128],
    chunks: int,
    out: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """``out[k, i, j] = Re sum_pq X_ip conj(X_jq) (L_p + conj(L_q)) / (-p_p - conj(p_q))``.

    The band's stationary moments in modal form (see
    :mod:`emdamper.vehicle.power_law`): ``X`` holds, per design, rows of
    residues over the poles ``p`` (``(N, m, n)``), ``L`` the poles' band
    integrals; ``out`` (``(N, m, m)``) is symmetric. The designs are split
    into ``chunks`` pieces run in parallel.
    """
    N, m, n = X.shape
    for chunk in numba.prange(chunks):
        G = np.empty((n, n), dtype=np.complex128)
        t = np.empty(n, dtype=np.complex128)
        for k in range(chunk * N // chunks, (chunk + 1) * N // chunks):
            for p in range(n):
                for q in range(n):
                    G[p, q] = (L[k, p] + L[k, q].conjugate()) * reciprocal(
                        -poles[k, p] - poles[k, q].conjugate()
                    )
            for i in range(m):
                for q in range(n):
                    total = 0j
                    for p in range(n):
                        total += X[k, i, p] * G[p, q]
                    t[q] = total
                for j in range(i, m):
                    value = 0.0
                    for q in range(n):
                        z = X[k, j, q]
                        value += t[q].real * z.real + t[q].imag * z.imag  # Re(t conj(z))
                    out[k, i, j] = value
                    out[k, j, i] = value


# Parallel from about 5 ms of work: a pole costs one pass over the nodes.
@parallel(
    rows=lambda a: a[0].size,
    work=lambda a: a[0].size * a[2].size,
    minimum=2_000_000,
    chunk=1024,
)
def quotient_sums(
    s: NDArray[np.complex128],
    s_beta: NDArray[np.complex128],
    f: NDArray[np.float64],
    f_beta: NDArray[np.float64],
    weights: NDArray[np.float64],
    out: NDArray[np.complex128],
) -> None:  # pragma: no cover - compiled
    """``out[i] = sum_j weights_j (f_beta_j - s_beta_i) / (f_j - s_i)``.

    The smooth part of the band integrals of
    :func:`emdamper.vehicle.power_law.band_integrals`. ``s`` is flat and
    off the real nodes ``f`` (a stable pole's ``s`` has a positive
    imaginary part); each quotient takes one real division.
    """
    for i in numba.prange(s.size):
        re, im = s[i].real, s[i].imag
        a, b = s_beta[i].real, s_beta[i].imag
        total_re = 0.0
        total_im = 0.0
        for j in range(f.size):
            # (u - j b) / (x - j im) = (u - j b)(x + j im) / (x^2 + im^2)
            x = f[j] - re
            scale = weights[j] / (x * x + im * im)
            u = f_beta[j] - a
            total_re += (u * x + b * im) * scale
            total_im += (u * im - b * x) * scale
        out[i] = complex(total_re, total_im)


# Parallel from about 2 ms of work: a design costs 2 n r complex divisions.
@parallel(
    rows=lambda a: a[0].shape[0],
    work=lambda a: a[0].size * a[4].size,
    minimum=1_000_000,
    chunk=256,
)
def product_residues(
    g: NDArray[np.complex128],
    lam: NDArray[np.complex128],
    d: NDArray[np.float64],
    kappa: NDArray[np.complex128],
    mu: NDArray[np.complex128],
    D: float,
    out: NDArray[np.complex128],
) -> None:  # pragma: no cover - compiled
    """The residues of the product ``H W`` of two partial-fraction expansions.

    ``H = d + sum_p g_p / (s - lam_p)``, ``W = D + sum_r kappa_r / (s - mu_r)``
    (no ``lam_p`` on a ``mu_r``). Per design ``k`` (rows of ``g``, ``lam``, ``d``; ``W`` shared):
    ``out[k, p] = g_p W(lam_p)`` and ``out[k, n + r] = kappa_r H(mu_r)``.
    """
    n, r = g.shape[1], mu.size
    for k in numba.prange(g.shape[0]):
        for p in range(n):
            total = complex(D, 0.0)
            for q in range(r):
                total += kappa[q] * reciprocal(lam[k, p] - mu[q])
            out[k, p] = g[k, p] * total
        for q in range(r):
            total = complex(d[k], 0.0)
            for p in range(n):
                total += g[k, p] * reciprocal(mu[q] - lam[k, p])
            out[k, n + q] = kappa[q] * total
