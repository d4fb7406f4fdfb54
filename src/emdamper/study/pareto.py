"""The Pareto front: the designs no other design beats in every objective.

Design ``q`` dominates ``p`` (every objective minimised) when it is no
worse in any objective and better in one. A sweep in lexicographic order
decides it exactly: whatever dominates ``p`` comes before it in that order,
and nothing after a design of the front can dominate it, so each design
needs checking only against the front found so far. Designs with a NaN
objective (infeasible, unstable) take no part; equal designs are both on
the front (neither beats the other).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.errors import InputError

__all__ = ["dominated", "pareto_front"]


def _objectives(values: ArrayLike) -> NDArray[np.float64]:
    array = np.asarray(values, dtype=float)
    if array.ndim != 2 or array.shape[1] == 0:
        raise InputError(
            f"objectives of shape {array.shape} are not allowed: give one row per design "
            "and one column per objective (designs, objectives)"
        )
    if np.any(np.isinf(array)):
        raise InputError("an objective is infinite: give NaN for a design to leave out")
    return array


def dominated(p: ArrayLike, others: ArrayLike) -> bool:
    """Whether any of ``others`` dominates ``p`` (all objectives minimised).

    Parameters
    ----------
    p : array_like
        One design's objectives, ``(k,)`` [each in its unit].
    others : array_like
        Designs' objectives, ``(n, k)`` [each in its unit].

    Returns
    -------
    bool
        True when some row is no worse than ``p`` everywhere and better
        somewhere.

    """
    p = np.asarray(p, dtype=float)
    others = np.atleast_2d(np.asarray(others, dtype=float))
    if others.size == 0:
        return False
    no_worse = np.all(others <= p, axis=1)
    better = np.any(others < p, axis=1)
    return bool(np.any(no_worse & better))


def pareto_front(values: ArrayLike) -> NDArray[np.intp]:
    """The indices of the non-dominated designs, in their original order.

    Parameters
    ----------
    values : array_like
        ``(designs, objectives)``, every objective minimised (negate one to
        maximise it) [each in its unit]; a row with a NaN is left out.

    Returns
    -------
    numpy.ndarray of int
        The rows of the Pareto front, ascending.

    Raises
    ------
    InputError
        For values that are not a 2-D table, or an infinite objective.

    Examples
    --------
    >>> pareto_front([[1.0, 4.0], [2.0, 2.0], [3.0, 3.0], [4.0, 1.0]]).tolist()
    [0, 1, 3]

    """
    array = _objectives(values)
    feasible = np.flatnonzero(~np.any(np.isnan(array), axis=1))
    # Lexicographic order: the first objective, then the next on ties.
    order = feasible[np.lexsort(array[feasible].T[::-1])]
    front: list[int] = []
    for i in order:
        if not dominated(array[i], array[front]):
            front.append(int(i))
    return np.sort(np.asarray(front, dtype=np.intp))
