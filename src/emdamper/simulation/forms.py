"""Power as a quadratic form kept in factors.

Every power of the absorber and of the vehicle is a product of two linear
quantities: a force times a speed, a damping times a speed squared, a
current times a voltage. A power is therefore kept as a short sum ::

    ``p(w) = sum_t c_t (a_t . w)(b_t . w)``

rather than as the symmetric matrix ``Q`` of ``p = w^T Q w``. A change of
variables ``w = T x`` maps only the rows ``a_t``, ``b_t``; the mean power
under a covariance ``P`` is ``sum_t c_t a_t P b_t^T``; the matrix is formed
only when asked for. For a sweep over 1e4 designs this spares building and
transforming 1e4 matrices per power.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.parameters import Value

__all__ = ["QuadraticForm", "along", "bilinear"]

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

    terms: tuple[tuple[Value, Array, Array], ...]

    @classmethod
    def product(cls, a: Array, b: Array, c: Any = 1.0) -> QuadraticForm:
        """The form ``c (a . w)(b . w)``.

        Parameters
        ----------
        a, b : numpy.ndarray
            Rows over ``w``, shape ``(..., size)``.
        c : float or numpy.ndarray
            The weight, per design or shared [the unit that makes the product a
            power, W].

        Returns
        -------
        QuadraticForm
            One term; ``b is a`` keeps it a square.

        """
        a = np.asarray(a, dtype=float)
        return cls(((c, a, a if b is a else np.asarray(b, dtype=float)),))

    def __add__(self, other: QuadraticForm) -> QuadraticForm:
        return QuadraticForm(self.terms + other.terms)

    def __neg__(self) -> QuadraticForm:
        return self.scaled(-1.0)

    def scaled(self, factor: Value) -> QuadraticForm:
        """The form times ``factor``.

        Parameters
        ----------
        factor : float or numpy.ndarray
            A number, or one per design [-].

        Returns
        -------
        QuadraticForm
            Every weight times ``factor``.

        """
        return QuadraticForm(tuple((factor * c, a, b) for c, a, b in self.terms))

    def substituted(self, T: Array) -> QuadraticForm:
        """The form in ``x`` where ``w = T x``.

        Parameters
        ----------
        T : numpy.ndarray
            The change of variables, shape ``(size, n)``.

        Returns
        -------
        QuadraticForm
            The same power as a form in ``x``; squares stay squares.

        """
        terms = []
        for c, a, b in self.terms:
            aT = a @ T
            terms.append((c, aT, aT if b is a else b @ T))  # squares stay squares
        return QuadraticForm(tuple(terms))

    def select(self, take: Callable[[Any, int], Any]) -> QuadraticForm:
        """The form with ``take(x, tail)`` applied to each weight (``tail = 0``) and row (1).

        ``tail`` is the number of trailing axes that belong to one design,
        so that ``take`` can index the designs' axes (``RideModel[...]``).

        Parameters
        ----------
        take : callable
            ``take(array, tail) -> array``.

        Returns
        -------
        QuadraticForm
            The form of the designs taken.

        """
        return QuadraticForm(tuple((take(c, 0), take(a, 1), take(b, 1)) for c, a, b in self.terms))

    def hermitian(self, x: Any) -> Any:
        """``Re(x^H Q x)`` at each frequency, for phasors ``x``.

        With ``x`` the variables per unit input, this integrated against the
        input's PSD gives the mean power.

        Parameters
        ----------
        x : numpy.ndarray of complex
            Phasors of ``w`` per unit input, shape ``(..., f, size)``.

        Returns
        -------
        numpy.ndarray
            [W per unit input squared], shape ``(..., f)``.

        """
        total: Any = 0.0
        for c, a, b in self.terms:
            total = total + np.asarray(c)[..., None] * np.real(
                np.conj(np.sum(x * a[..., None, :], -1)) * np.sum(x * b[..., None, :], -1)
            )
        return total

    def matrix(self) -> Array:
        """The symmetric ``Q`` with ``p = w^T Q w``.

        Returns
        -------
        numpy.ndarray
            Shape ``(..., size, size)`` [W per unit of ``w`` squared].

        """
        total: Any = 0.0
        for c, a, b in self.terms:
            outer = a[..., :, None] * b[..., None, :]
            total = total + 0.5 * np.asarray(c)[..., None, None] * (
                outer + np.swapaxes(outer, -1, -2)
            )
        return np.asarray(total)

    def mean(self, P: Array) -> Value:
        """``E[p]`` when ``w`` has zero mean and covariance ``P``.

        Parameters
        ----------
        P : numpy.ndarray
            Covariance of ``w``, shape ``(..., size, size)``.

        Returns
        -------
        float or numpy.ndarray
            The mean power [W], per design.

        """
        total: Any = 0.0
        for c, a, b in self.terms:
            total = total + c * bilinear(a, P, b)
        mean: Value = total
        return mean


def bilinear(a: Array, P: Array, b: Array) -> Value:
    """``a P b^T`` for rows ``a``, ``b`` and matrices ``P``, broadcast.

    A batch of matrices takes a compiled loop: ``einsum`` over 1e4 designs
    costs several times more.

    Parameters
    ----------
    a, b : numpy.ndarray
        Rows, shape ``(..., n)``.
    P : numpy.ndarray
        Matrices, shape ``(..., n, n)``.

    Returns
    -------
    float or numpy.ndarray
        One value per design, in the unit of ``a P b``.

    """
    if P.ndim == 2 and a.ndim == 1 and b.ndim == 1:
        return float(a @ (P @ b))  # one design: a tenth of einsum's overhead
    if P.ndim < 3:
        value: Value = np.einsum("...i,...ij,...j->...", a, P, b)
        return value
    from emdamper.simulation._kernels import bilinear as kernel

    shape = np.broadcast_shapes(a.shape[:-1], P.shape[:-2], b.shape[:-1])
    flat = [
        np.broadcast_to(x, (*shape, *x.shape[-k:])).reshape(-1, *x.shape[-k:])
        for x, k in ((a, 1), (P, 2), (b, 1))
    ]
    out = np.empty(flat[1].shape[0])
    kernel(flat[0], flat[1], flat[2], out)
    return out.reshape(shape)


def along(forms: Mapping[str, QuadraticForm], x: Array) -> dict[str, Array]:
    """Each form's ``p(x_k)`` at every sample of a record of one design.

    Every row of every term is applied to the record in one matrix product
    (a power of a vehicle is a handful of rows), then each power is a short
    sum of products of those lines: no ``(K, n)`` temporary per power, as
    ``sum((x @ Q) * x)`` would make.

    Parameters
    ----------
    forms : mapping of str to QuadraticForm
        The powers, with rows of one design (shape ``(size,)``).
    x : numpy.ndarray
        The variables at each sample, shape ``(K, size)``; a strided view
        (the first columns of a wider record) is not copied.

    Returns
    -------
    dict of str to numpy.ndarray
        The power at each sample [W], shape ``(K,)``, in the order of ``forms``.

    """
    rows: list[Array] = []
    slots: dict[int, int] = {}  # id of a row -> its line

    def line(row: Array) -> int:
        if id(row) not in slots:
            slots[id(row)] = len(rows)
            rows.append(row)
        return slots[id(row)]

    plan = {
        name: [(float(c), line(a), line(b)) for c, a, b in form.terms]
        for name, form in forms.items()
    }
    lines = np.stack(rows) @ x.T if rows else np.zeros((0, x.shape[0]))
    result = {}
    for name, terms in plan.items():
        total = np.zeros(x.shape[0])
        for c, i, j in terms:
            total += c * lines[i] * lines[j]
        result[name] = total
    return result
