"""Power as a quadratic form kept in factors.

Every power of the absorber and of the vehicle is a product of two linear
quantities: a force times a speed, a damping times a speed squared, a
current times a voltage. A power is therefore kept as a short sum

    ``p(w) = sum_t c_t (a_t . w)(b_t . w)``

rather than as the symmetric matrix ``Q`` of ``p = w^T Q w``. A change of
variables ``w = T x`` maps only the rows ``a_t``, ``b_t``; the mean power
under a covariance ``P`` is ``sum_t c_t a_t P b_t^T``; the matrix is formed
only when asked for. For a sweep over 1e4 designs this spares building and
transforming 1e4 matrices per power.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["QuadraticForm", "bilinear"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class QuadraticForm:
    """``p(w) = sum_t c_t (a_t . w)(b_t . w)``; leading axes of the rows index designs.

    Attributes
    ----------
    terms : tuple of (c, a, b)
        ``c`` a float or an array of the designs' shape, ``a`` and ``b``
        rows of shape ``(..., size)``.

    """

    terms: tuple[tuple[Any, Array, Array], ...]

    @classmethod
    def product(cls, a: Array, b: Array, c: Any = 1.0) -> QuadraticForm:
        """The form ``c (a . w)(b . w)``."""
        a = np.asarray(a, dtype=float)
        return cls(((c, a, a if b is a else np.asarray(b, dtype=float)),))

    def __add__(self, other: QuadraticForm) -> QuadraticForm:
        return QuadraticForm(self.terms + other.terms)

    def __neg__(self) -> QuadraticForm:
        return self.scaled(-1.0)

    def scaled(self, factor: Any) -> QuadraticForm:
        """The form times ``factor`` (a float or per design)."""
        return QuadraticForm(tuple((factor * c, a, b) for c, a, b in self.terms))

    def substituted(self, T: Array) -> QuadraticForm:
        """The form in ``x`` where ``w = T x`` (``T`` of shape ``(size, n)``)."""
        terms = []
        for c, a, b in self.terms:
            aT = a @ T
            terms.append((c, aT, aT if b is a else b @ T))  # squares stay squares
        return QuadraticForm(tuple(terms))

    def select(self, take: Callable[[Any, int], Any]) -> QuadraticForm:
        """The form with ``take(x, tail)`` applied to each weight (``tail = 0``) and row (1).

        ``tail`` is the number of trailing axes that belong to one design,
        so that ``take`` can index the designs' axes (``RideModel[...]``).
        """
        return QuadraticForm(tuple((take(c, 0), take(a, 1), take(b, 1)) for c, a, b in self.terms))

    def hermitian(self, x: Any) -> Any:
        """``Re(x^H Q x)`` at each frequency, for phasors ``x`` of shape ``(..., f, size)``.

        With ``x`` the variables per unit input, this integrated against the
        input's PSD gives the mean power.
        """
        total: Any = 0.0
        for c, a, b in self.terms:
            total = total + np.asarray(c)[..., None] * np.real(
                np.conj(np.sum(x * a[..., None, :], -1)) * np.sum(x * b[..., None, :], -1)
            )
        return total

    def matrix(self) -> Array:
        """The symmetric ``Q`` with ``p = w^T Q w``, shape ``(..., size, size)``."""
        total: Any = 0.0
        for c, a, b in self.terms:
            outer = a[..., :, None] * b[..., None, :]
            total = total + 0.5 * np.asarray(c)[..., None, None] * (
                outer + np.swapaxes(outer, -1, -2)
            )
        return np.asarray(total)

    def mean(self, P: Array) -> Any:
        """``E[p]`` when ``w`` has zero mean and covariance ``P`` (``(..., size, size)``)."""
        total: Any = 0.0
        for c, a, b in self.terms:
            total = total + c * bilinear(a, P, b)
        return total


def bilinear(a: Array, P: Array, b: Array) -> Any:
    """``a P b^T`` for rows ``a``, ``b`` (..., n) and matrices ``P`` (..., n, n), broadcast.

    A batch of matrices takes a compiled loop: ``einsum`` over 1e4 designs
    costs several times more.
    """
    if P.ndim < 3:
        return np.einsum("...i,...ij,...j->...", a, P, b)
    from emdamper.simulation._kernels import bilinear as kernel

    shape = np.broadcast_shapes(a.shape[:-1], P.shape[:-2], b.shape[:-1])
    flat = [
        np.broadcast_to(x, (*shape, *x.shape[-k:])).reshape(-1, *x.shape[-k:])
        for x, k in ((a, 1), (P, 2), (b, 1))
    ]
    out = np.empty(flat[1].shape[0])
    kernel(flat[0], flat[1], flat[2], out)
    return out.reshape(shape)
