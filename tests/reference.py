"""MODEL.md's formulas transcribed literally, as an independent route.

Nothing here imports emdamper's evaluation code: D, H_a and H_v are written
exactly as MODEL.md prints them (with the factor c_1), and the rigid case
uses MODEL.md's separately printed c_1 -> inf formula.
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
    """c_t of MODEL.md for F_a = -c_a v."""
    return H_a(s, m_eq, c_eq, c_1, c_m, k_m) * (s * m_eq + c_eq + c_a)


def values(p):
    return (p.m_eq, p.c_eq, p.c_1, p.c_m, p.k_m)


def jw(f_hz):
    return 2j * np.pi * np.asarray(f_hz, dtype=float)
