"""Rational functions of ``s`` with numerator and denominator of degree <= 2.

Every transfer function of the model (``H_a``, ``H_v``, ``c_t``) is of this
form: evaluated here on the imaginary axis for whole arrays of devices and
frequencies at once. On ``s = j omega`` its squared magnitude, real part and
phase condition are polynomials of low degree in ``u = omega**2``, so the
stationary points that define the dynamic features are roots of quadratics
or cubics (:func:`real_roots`; the features themselves are computed device
by device in one compiled pass, :mod:`emdamper.features`).

Coefficient arrays have the polynomial axis last, highest power first
(NumPy's ``polyval`` order); leading axes index devices and broadcast.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper._kernels import KERNELS
from emdamper.errors import InputError

__all__ = ["Rational", "real_roots"]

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
