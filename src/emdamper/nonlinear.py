"""The nonlinear engine: force and power limits of the drive, Coulomb friction.

The linear plant is stepped with its exact update (:mod:`emdamper.discretization`);
the machine force ``F_a = limited(F_cmd - c_a v)`` (or ``- c_a v_eq``) and the
friction ``-coulomb tanh(v_eq / coulomb_speed)`` enter as inputs held linearly
over each step between their values at its two ends, the end value from a
predictor step (:func:`emdamper._compiled.nonlinear_states`). The scheme is
second order in the step; the force never exceeds its limit, because a line
between two values within the limit stays within it. The energies are then
exact for the inputs actually applied, so the balance still closes to
rounding.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from emdamper.discretization import Discrete
from emdamper.plant import Plant

if TYPE_CHECKING:
    from emdamper.simulation import Limits

__all__ = ["run_nonlinear"]

Array = NDArray[np.float64]
Index = NDArray[np.int64]


def run_nonlinear(
    discrete: Discrete,
    plant: Plant,
    U: Array,
    hold: str,
    x0: Array,
    device: Index,
    record: Index,
    c_a: float,
    closure: str,
    limits: Limits,
    progress: Callable[[float], None] | None,
    law_state: Array | None = None,
    v_eq: int | Sequence[int] = 1,
) -> tuple[Array, Array, Array]:
    """States, applied inputs and their per-step slopes, batch row by batch row.

    The law is the absorber's ``F_cmd - c_a v`` (closure ``free-end``) or
    ``F_cmd - c_a v_eq`` (``machine``), for a plant with the input columns
    ``[v, F_a, F_f]``. For a vehicle, ``law_state`` (a row over the states,
    or one row per machine, shape ``(m, n)``) replaces it, and ``v_eq`` is
    the index of each machine's ``v_eq`` state (where its power limit and
    friction act); the plant's input columns are then the external ones
    followed by each machine's ``[F_a, F_f]`` (:func:`~emdamper._compiled.nonlinear_states`).
    """
    from emdamper._compiled import nonlinear_states
    from emdamper.simulation import segments

    Phi, G_u, G_d = discrete.flat()
    batch, samples, q = len(device), U.shape[1], U.shape[2]
    n = plant.n_states
    rows = Phi.shape[0]
    machines = np.atleast_1d(np.asarray(v_eq, dtype=np.int64))
    m = machines.size
    state = np.zeros((rows, m, n))
    inputs_row = np.zeros((rows, m, q))
    if law_state is not None:
        state[:] = np.reshape(law_state, (m, n))
    else:
        # The absorber: its command F_cmd is sampled in column 1.
        inputs_row[:, 0, 1] = 1.0
        if closure == "free-end":
            inputs_row[:, 0, 0] = -c_a
        else:
            state[:, 0, 1] = -c_a
    X = np.empty((batch, samples, n))
    inputs = np.empty((batch, samples, q))
    slopes = np.empty((batch, samples, q))
    for rows_, times_, done in segments(batch, samples):
        start = X[rows_, times_.start] if times_.start else x0[rows_]
        nonlinear_states(
            Phi,
            G_u,
            G_d,
            U[:, times_],
            hold == "foh",
            np.ascontiguousarray(start),
            device[rows_],
            record[rows_],
            state,
            inputs_row,
            machines,
            limits.force,
            limits.power,
            limits.coulomb,
            limits.coulomb_speed,
            X[rows_, times_],
            inputs[rows_, times_],
            slopes[rows_, times_],
        )
        if progress is not None:
            progress(done)
    return X, inputs, slopes
