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

from emdamper._kernels import KERNELS
from emdamper.errors import InputError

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

    def on_imaginary_axis(
        self, omega: ArrayLike, scale: float = 1.0, out: NDArray[np.complex128] | None = None
    ) -> NDArray[np.complex128]:
        """Evaluate at ``s = j scale omega`` for every device and every ``omega``.

        Parameters
        ----------
        omega : array_like
            Real angular frequencies [rad/s], a 1-D array (or a scalar); with
            ``scale``, any real variable proportional to them.
        scale : float
            ``s = j scale omega`` [-]: ``2 pi`` takes frequencies in Hz. The
            coefficients are scaled instead of the grid (``c_k scale^k``),
            which spares a pass over a long grid.
        out : numpy.ndarray of complex, optional
            Where to write the result [the function's unit] (C-contiguous
            complex128 of the result's shape): a sweep that reuses its output skips touching fresh
            memory, a large part of its time.

        Returns
        -------
        numpy.ndarray of complex
            Shape ``self.shape + omega.shape``: the outer product of devices
            and frequencies, computed in one fused pass (compiled for long
            grids): the layout of a design sweep, and of a single response.

        """
        w = np.asarray(omega, dtype=np.float64)
        if w.ndim > 1:
            raise ValueError(f"omega must be 1-D, got shape {w.shape}")
        shape = self.shape
        num = np.broadcast_to(self.numerator, (*shape, 3)).reshape(-1, 3)
        den = np.broadcast_to(self.denominator, (*shape, 3)).reshape(-1, 3)
        powers = np.array([scale * scale, scale, 1.0])  # highest power first
        coefficients = np.ascontiguousarray(np.concatenate([num * powers, den * powers], axis=1))
        flat = np.atleast_1d(w)
        if out is None:
            out = np.empty((*shape, *w.shape), dtype=np.complex128)
        elif (
            not isinstance(out, np.ndarray)
            or out.dtype != np.complex128
            or out.shape != (*shape, *w.shape)
            or not out.flags.c_contiguous
            or not out.flags.writeable
        ):
            raise InputError(
                f"out must be a writeable C-contiguous complex128 array of shape "
                f"{(*shape, *w.shape)}, got "
                + (
                    f"{out.dtype} of shape {out.shape}"
                    if isinstance(out, np.ndarray)
                    else type(out).__name__
                )
            )
        rows = out.reshape(coefficients.shape[0], flat.size)  # a view: out is contiguous
        kernel = KERNELS.pick("rational_on_imaginary_axis", rows.size)
        kernel(coefficients, np.ascontiguousarray(flat), rows)
        return out

    def squared_magnitude(self) -> tuple[Array, Array]:
        """``|N(j w)|**2`` and ``|D(j w)|**2`` as quadratics in ``u = w**2``.

        Returns
        -------
        numerator, denominator : numpy.ndarray
            Coefficients ``(..., 3)`` each, highest power first.

        """
        return _squared_modulus(self.numerator), _squared_modulus(self.denominator)

    def real_part(self) -> Array:
        """``Re(N(j w) conj(D(j w)))`` as a quadratic in ``u = w**2``.

        Returns
        -------
        numpy.ndarray
            Coefficients ``(..., 3)``, highest power first; ``Re H`` is this over
            ``|D|**2``, so it has the sign of ``Re H``.

        """
        n2, n1, n0 = _split(self.numerator)
        d2, d1, d0 = _split(self.denominator)
        middle = _difference(n1 * d1, -n0 * d2, -n2 * d0)
        return np.stack(np.broadcast_arrays(n2 * d2, middle, n0 * d0), axis=-1)


def _difference(*terms: Array) -> Array:
    """The sum of ``terms``, exactly 0 where it is below their rounding level.

    Coefficients here are sums of products that cancel exactly for some
    devices (a pole-zero cancellation makes ``|H_v|`` constant, say); their
    floating-point value is then noise that would put spurious stationary
    points anywhere. Below ``8 eps`` of the terms' magnitudes a sum is
    indistinguishable from zero, so it is made zero.
    """
    # Term by term, in order: the sums NumPy's reduction over a stack of the
    # terms would give, without the stack.
    total, scale = terms[0], np.abs(terms[0])
    for term in terms[1:]:
        total = total + term
        scale = scale + np.abs(term)
    return np.where(np.abs(total) <= 8.0 * np.finfo(float).eps * scale, 0.0, total)


def _split(c: Array) -> tuple[Array, Array, Array]:
    return c[..., 0], c[..., 1], c[..., 2]


def _squared_modulus(c: Array) -> Array:
    # |c0 - c2 u + j w c1|^2 = c2^2 u^2 + (c1^2 - 2 c0 c2) u + c0^2
    c2, c1, c0 = _split(c)
    return np.stack((c2 * c2, _difference(c1 * c1, -2.0 * c0 * c2), c0 * c0), axis=-1)


def real_roots(c: ArrayLike) -> Array:
    """Real roots of polynomials of degree <= 3, NaN where a root is not real.

    Parameters
    ----------
    c : array_like
        Coefficients along the last axis (2, 3 or 4 of them, highest first)
        [any unit: the roots do not depend on it]. Leading zeros lower the
        degree.

    Returns
    -------
    numpy.ndarray
        Shape ``c.shape[:-1] + (c.shape[-1] - 1,)``: the real roots, NaN in the
        slots of complex or absent roots. Closed forms, cancellation-free
        deflation and Newton polishing keep each root's relative accuracy to
        a few ulps unless it is (nearly) multiple, even for roots many
        decades apart (one device at a time; compiled for batches).

    Examples
    --------
    >>> real_roots([1.0, -3.0, 2.0]).tolist()
    [2.0, 1.0]
    >>> real_roots([1.0, 0.0, 1.0]).tolist()
    [nan, nan]

    """
    coefficients = np.asarray(c, dtype=np.float64)
    size = coefficients.shape[-1]
    if size not in (2, 3, 4):
        raise ValueError(f"degree {size - 1} polynomials are not supported (1 to 3)")
    rows = np.ascontiguousarray(coefficients.reshape(-1, size))
    out = np.empty((rows.shape[0], size - 1))
    KERNELS.pick("real_roots", rows.shape[0])(rows, out)
    return out.reshape(*coefficients.shape[:-1], size - 1)


def quotient_stationary(numerator: Array, denominator: Array) -> Array:
    """Numerator of ``d/du (N(u)/D(u))`` for quadratics ``N``, ``D`` in ``u``.

    ``N' D - N D'`` has degree 2 (the cubic terms cancel exactly); its sign is
    that of the derivative of ``N/D``.

    Parameters
    ----------
    numerator, denominator : numpy.ndarray
        Quadratics in ``u``, coefficients ``(..., 3)``.

    Returns
    -------
    numpy.ndarray
        The quadratic's coefficients ``(..., 3)``, highest power first.

    Examples
    --------
    >>> import numpy as np
    >>> quotient_stationary(np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 1.0])).tolist()
    [-1.0, 0.0, 1.0]

    """
    n2, n1, n0 = _split(numerator)
    d2, d1, d0 = _split(denominator)
    return np.stack(
        np.broadcast_arrays(
            _difference(n2 * d1, -n1 * d2),
            2.0 * _difference(n2 * d0, -n0 * d2),
            _difference(n1 * d0, -n0 * d1),
        ),
        axis=-1,
    )


def phase_stationary(real_part: Array, imaginary_part: Array) -> Array:
    """Numerator of ``d phase / d omega`` (up to a positive factor), a cubic in ``u``.

    With ``P(u) = Re(N conj D)`` (quadratic) and ``omega Q(u) = Im(N conj D)``
    (``Q`` linear), ``phase = atan2(omega Q, P)`` and its derivative has the
    sign of ``(Q + 2 u Q') P - 2 u Q P'``.

    Parameters
    ----------
    real_part : numpy.ndarray
        ``P``, coefficients ``(..., 3)``.
    imaginary_part : numpy.ndarray
        ``Q`` padded to ``(..., 3)`` (its first coefficient zero).

    Returns
    -------
    numpy.ndarray
        The cubic's coefficients ``(..., 4)``, highest power first.

    Examples
    --------
    >>> import numpy as np
    >>> phase_stationary(np.array([1.0, -3.0, 2.0]), np.array([0.0, 1.0, 1.0])).tolist()
    [-1.0, -6.0, 9.0, 2.0]

    """
    p2, p1, p0 = _split(real_part)
    q1, q0 = imaginary_part[..., 1], imaginary_part[..., 2]
    return np.stack(
        np.broadcast_arrays(
            -q1 * p2,
            _difference(q1 * p1, -3.0 * q0 * p2),
            _difference(3.0 * q1 * p0, -q0 * p1),
            q0 * p0,
        ),
        axis=-1,
    )


def level_crossing(numerator: Array, denominator: Array, level: ArrayLike) -> Array:
    """Coefficients of ``N(u) - level * D(u)``: its roots are where ``N/D = level``.

    Parameters
    ----------
    numerator, denominator : numpy.ndarray
        Polynomials in ``u``, coefficients along the last axis.
    level : float or array_like
        The level, per device [the unit of ``N/D``].

    Returns
    -------
    numpy.ndarray
        The polynomial's coefficients, highest power first.

    Examples
    --------
    >>> import numpy as np
    >>> level_crossing(np.array([1.0, 0.0, 4.0]), np.array([0.0, 1.0, 1.0]), 2.0).tolist()
    [1.0, -2.0, 2.0]

    """
    level = np.asarray(level, dtype=np.float64)[..., None]
    return np.asarray(numerator - level * denominator)
