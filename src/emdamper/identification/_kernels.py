"""Compiled loops (numba) of identification: the direct route's projection.

Imported lazily by the function that needs it, so importing the wing does
not pay for numba's start-up; cached on disk after the first compilation.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["project_out"]


# Reassociation lets the sum run in vector lanes; the records are finite.
@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"reassoc", "contract"})
def _dot(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:  # pragma: no cover
    total = 0.0
    for k in range(a.size):
        total += a[k] * b[k]
    return total


@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"contract"})
def project_out(
    error: NDArray[np.float64],
    first: NDArray[np.float64],
    second: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """``out[n] = error[n]`` less its projection on the span of ``first[n]``, ``second[n]``.

    Gram-Schmidt on the two directions, each normalised first, the second
    orthogonalised twice (once is not enough when the two are nearly
    parallel); a second direction inside the first's span (its remainder
    below 1e-12) is dropped. One work row per set, no temporaries of the
    record's length beyond it.
    """
    samples = error.shape[1]
    u = np.empty(samples)
    w = np.empty(samples)
    for n in range(error.shape[0]):
        a = np.sqrt(_dot(first[n], first[n]))
        b = np.sqrt(_dot(second[n], second[n]))
        a = 1.0 / a if a > 1e-300 else 0.0
        b = 1.0 / b if b > 1e-300 else 0.0
        for k in range(samples):
            u[k] = first[n, k] * a
            w[k] = second[n, k] * b
        for _ in range(2):
            c = _dot(u, w)
            for k in range(samples):
                w[k] -= c * u[k]
        norm = np.sqrt(_dot(w, w))
        scale = 1.0 / norm if norm > 1e-12 else 0.0
        for k in range(samples):
            w[k] *= scale
        cu = _dot(u, error[n])
        cw = _dot(w, error[n])
        for k in range(samples):
            out[n, k] = error[n, k] - cu * u[k] - cw * w[k]
