"""Rational functions of ``s`` with numerator and denominator of degree <= 2.

Every transfer function of the model (``H_a``, ``H_v``, ``c_t``) is of this
form. On the imaginary axis ``s = j omega`` its squared magnitude, real part
and phase condition are polynomials of low degree in ``u = omega**2``, so the
stationary points that define the dynamic features are roots of quadratics
or cubics: they are found exactly here, for whole arrays of devices at once,
without any frequency grid.

Coefficient arrays have the polynomial axis last, highest power first
(NumPy's ``polyval`` order); leading axes index devices and broadcast.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Rational",
    "level_crossing",
    "phase_stationary",
    "quotient_stationary",
    "real_roots",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Rational:
    """``numerator(s) / denominator(s)``, both of degree <= 2.

    Parameters
    ----------
    numerator, denominator : numpy.ndarray
        Coefficients ``[c2, c1, c0]`` along the last axis (highest power
        first), shape ``device_shape + (3,)``; a lower degree has leading
        zeros.

    """

    numerator: Array
    denominator: Array

    @property
    def shape(self) -> tuple[int, ...]:
        """Device shape (without the coefficient axis)."""
        return np.broadcast_shapes(self.numerator.shape[:-1], self.denominator.shape[:-1])

    def __call__(self, s: ArrayLike) -> NDArray[np.complex128]:
        """Evaluate at complex frequencies ``s`` [rad/s] (broadcast against the devices).

        Horner's rule on degree-2 polynomials: three multiply-adds per
        polynomial, no overflow for ``|s|`` up to ~1e100.
        """
        s = np.asarray(s)
        n, d = self.numerator, self.denominator
        num = (n[..., 0] * s + n[..., 1]) * s + n[..., 2]
        den = (d[..., 0] * s + d[..., 1]) * s + d[..., 2]
        return np.asarray(num / den, dtype=np.complex128)

    def squared_magnitude(self) -> tuple[Array, Array]:
        """``|N(j w)|**2`` and ``|D(j w)|**2`` as quadratics in ``u = w**2``."""
        return _squared_modulus(self.numerator), _squared_modulus(self.denominator)

    def real_part(self) -> Array:
        """``Re(N(j w) conj(D(j w)))`` as a quadratic in ``u``; ``Re H = it / |D|**2``."""
        n2, n1, n0 = _split(self.numerator)
        d2, d1, d0 = _split(self.denominator)
        return np.stack(np.broadcast_arrays(n2 * d2, n1 * d1 - n0 * d2 - n2 * d0, n0 * d0), axis=-1)

    def imaginary_part(self) -> Array:
        """``Im(N(j w) conj(D(j w))) / w`` as a linear polynomial in ``u`` (padded to 3)."""
        n2, n1, n0 = _split(self.numerator)
        d2, d1, d0 = _split(self.denominator)
        q1 = n2 * d1 - n1 * d2
        q0 = n1 * d0 - n0 * d1
        return np.stack(np.broadcast_arrays(np.zeros_like(q1), q1, q0), axis=-1)


def _split(c: Array) -> tuple[Array, Array, Array]:
    return c[..., 0], c[..., 1], c[..., 2]


def _squared_modulus(c: Array) -> Array:
    # |c0 - c2 u + j w c1|^2 = c2^2 u^2 + (c1^2 - 2 c0 c2) u + c0^2
    c2, c1, c0 = _split(c)
    return np.stack((c2 * c2, c1 * c1 - 2.0 * c0 * c2, c0 * c0), axis=-1)


def polyval(c: Array, u: ArrayLike) -> Array:
    """Evaluate polynomials (last axis, highest first) at ``u``, element by element."""
    u = np.asarray(u, dtype=np.float64)
    out = np.zeros(np.broadcast_shapes(c.shape[:-1], u.shape))
    for k in range(c.shape[-1]):
        out = out * u + c[..., k]
    return out


def polyder(c: Array) -> Array:
    """Derivative of polynomials along the last axis (degree drops by one)."""
    degree = c.shape[-1] - 1
    powers = np.arange(degree, 0, -1, dtype=np.float64)
    return c[..., :-1] * powers


def real_roots(c: Array) -> Array:
    """Real roots of polynomials of degree <= 3, NaN where a root is not real.

    Parameters
    ----------
    c : numpy.ndarray
        Coefficients along the last axis (2, 3 or 4 of them, highest first).
        Leading zeros lower the degree.

    Returns
    -------
    numpy.ndarray
        Shape ``c.shape[:-1] + (c.shape[-1] - 1,)``: the real roots, NaN in the
        slots of complex or absent roots. Each root is polished by Newton
        steps on the original polynomial, so it is accurate to a few ulps
        unless it is (nearly) multiple.

    """
    c = np.asarray(c, dtype=np.float64)
    size = c.shape[-1]
    if size == 4:
        roots = _cubic_roots(c)
    elif size == 3:
        roots = _quadratic_roots(c[..., 0], c[..., 1], c[..., 2])
    elif size == 2:
        with np.errstate(divide="ignore", invalid="ignore"):
            roots = np.where(c[..., :1] != 0, -c[..., 1:] / c[..., :1], np.nan)
    else:
        raise ValueError(f"degree {size - 1} polynomials are not supported (at most 3)")
    return _polish(c, roots)


def _quadratic_roots(a: Array, b: Array, c: Array) -> Array:
    # Cancellation-free form: q = -(b + sign(b) sqrt(b^2 - 4ac)) / 2,
    # roots q/a and c/q; a == 0 falls back to the linear root.
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - 4.0 * a * c
        sqrt_disc = np.sqrt(np.where(disc >= 0, disc, np.nan))
        q = -0.5 * (b + np.copysign(sqrt_disc, b))
        r1 = np.where(a != 0, q / a, np.where(b != 0, -c / b, np.nan))
        r2 = np.where(a != 0, np.where(q != 0, c / q, 0.0), np.nan)
    return np.stack(np.broadcast_arrays(r1, r2), axis=-1)


def _cubic_roots(c: Array) -> Array:
    leading = c[..., 0]
    cubic = leading != 0
    out = np.full((*c.shape[:-1], 3), np.nan)
    out[..., :2] = _quadratic_roots(c[..., 1], c[..., 2], c[..., 3])
    if np.any(cubic):
        rows = c[cubic]
        monic = rows[:, 1:] / rows[:, :1]
        companion = np.zeros((rows.shape[0], 3, 3))
        companion[:, 0, :] = -monic
        companion[:, 1, 0] = 1.0
        companion[:, 2, 1] = 1.0
        eig = np.linalg.eigvals(companion)
        scale = np.maximum(np.abs(eig), np.finfo(float).tiny)
        real = np.abs(eig.imag) <= 1e-7 * scale
        out[cubic] = np.where(real, eig.real, np.nan)
    return out


def _polish(c: Array, roots: Array, steps: int = 3) -> Array:
    coefficients = c[..., None, :]
    derivative = polyder(c)[..., None, :]
    x = roots
    for _ in range(steps):
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = polyval(derivative, x)
            step = np.where(slope != 0, polyval(coefficients, x) / slope, 0.0)
        # A Newton step larger than the root itself means a (near) multiple
        # root: keep the closed-form value there.
        x = np.where(np.abs(step) < 0.5 * np.abs(x) + 1e-300, x - step, x)
    return x


def quotient_stationary(numerator: Array, denominator: Array) -> Array:
    """Numerator of ``d/du (N(u)/D(u))`` for quadratics ``N``, ``D`` in ``u``.

    ``N' D - N D'`` has degree 2 (the cubic terms cancel exactly); its sign is
    that of the derivative of ``N/D``.
    """
    n2, n1, n0 = _split(numerator)
    d2, d1, d0 = _split(denominator)
    return np.stack(
        np.broadcast_arrays(n2 * d1 - n1 * d2, 2.0 * (n2 * d0 - n0 * d2), n1 * d0 - n0 * d1),
        axis=-1,
    )


def phase_stationary(real_part: Array, imaginary_part: Array) -> Array:
    """Numerator of ``d phase / d omega`` (up to a positive factor), a cubic in ``u``.

    With ``P(u) = Re(N conj D)`` (quadratic) and ``omega Q(u) = Im(N conj D)``
    (``Q`` linear), ``phase = atan2(omega Q, P)`` and its derivative has the
    sign of ``(Q + 2 u Q') P - 2 u Q P'``.
    """
    p2, p1, p0 = _split(real_part)
    q1, q0 = imaginary_part[..., 1], imaginary_part[..., 2]
    return np.stack(
        np.broadcast_arrays(-q1 * p2, q1 * p1 - 3.0 * q0 * p2, 3.0 * q1 * p0 - q0 * p1, q0 * p0),
        axis=-1,
    )


def level_crossing(numerator: Array, denominator: Array, level: ArrayLike) -> Array:
    """Coefficients of ``N(u) - level * D(u)``: its roots are where ``N/D = level``."""
    level = np.asarray(level, dtype=np.float64)[..., None]
    return np.asarray(numerator - level * denominator)
