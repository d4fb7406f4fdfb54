"""The paper's formulas transcribed literally, as an independent route.

Nothing here imports emdamper's evaluation code: D, H_a and H_v are written
exactly as the paper prints them (with the factor c_1), and the rigid case
uses the paper's separately printed c_1 -> inf formula.
"""

from __future__ import annotations

import math

import numpy as np


def D(s, m_eq, c_eq, c_1, c_m, k_m):
    return c_1 * (k_m + s * c_m) + (s * m_eq + c_eq) * (k_m + s * (c_m + c_1))


def H_a(s, m_eq, c_eq, c_1, c_m, k_m):
    if math.isinf(c_1):
        return (k_m + s * c_m) / (m_eq * s**2 + (c_eq + c_m) * s + k_m)
    return c_1 * (k_m + s * c_m) / D(s, m_eq, c_eq, c_1, c_m, k_m)


def H_v(s, m_eq, c_eq, c_1, c_m, k_m):
    return H_a(s, m_eq, c_eq, c_1, c_m, k_m) * (s * m_eq + c_eq)


def series_impedance(s, m_eq, c_eq, c_1, c_m, k_m):
    """H_v as three impedances in series: (s m + c_eq), c_1, (k_m + s c_m)/s."""
    admittance = 1.0 / (s * m_eq + c_eq) + 1.0 / (k_m / s + c_m)
    if not math.isinf(c_1):
        admittance = admittance + 1.0 / c_1
    return 1.0 / admittance


def c_t(s, c_a, m_eq, c_eq, c_1, c_m, k_m):
    """c_t of the paper for F_a = -c_a v."""
    return H_a(s, m_eq, c_eq, c_1, c_m, k_m) * (s * m_eq + c_eq + c_a)


def values(p):
    return (p.m_eq, p.c_eq, p.c_1, p.c_m, p.k_m)


def jw(f_hz):
    return 2j * np.pi * np.asarray(f_hz, dtype=float)


def variance_40_digits(A, b, intensity, c):
    """``c P c^T`` with ``A P + P A^T + intensity b b^T = 0``, in 40-digit arithmetic (mpmath).

    The upper triangle of ``P`` as unknowns, solved by mpmath's LU: slow,
    but free of the rounding that a stiff ``A`` amplifies in double
    precision.
    """
    import mpmath as mp

    with mp.workdps(40):
        n = A.shape[0]
        pairs = [(i, j) for i in range(n) for j in range(i, n)]
        where = {pair: k for k, pair in enumerate(pairs)}

        def unknown(i, j):
            return where[(i, j) if i <= j else (j, i)]

        M = mp.zeros(len(pairs), len(pairs))
        rhs = mp.zeros(len(pairs), 1)
        for row, (i, j) in enumerate(pairs):
            for k in range(n):
                M[row, unknown(k, j)] += mp.mpf(float(A[i, k]))
                M[row, unknown(i, k)] += mp.mpf(float(A[j, k]))
            rhs[row] = -mp.mpf(float(intensity)) * mp.mpf(float(b[i])) * mp.mpf(float(b[j]))
        x = mp.lu_solve(M, rhs)
        return float(
            mp.fsum(
                mp.mpf(float(c[i])) * x[unknown(i, j)] * mp.mpf(float(c[j]))
                for i in range(n)
                for j in range(n)
            )
        )
