"""The two-state batch kernel steps four rows together: each row as if alone.

``simulation._kernels.linear_outputs`` takes the rows of a two-state batch
four at a time (and the rows left over one by one). Against a plain
recursion written here, for row counts around multiples of four, mixed
devices and records, several outputs, both holds, and the checks that ride
along (a speed that is not finite in one row; an irregular time step,
flagged on row 0 only).
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper.simulation._kernels import linear_outputs


def reference(Phi, g_u, g_d, C, d, V, foh, x0, device, record):
    rows, outputs, steps = len(device), C.shape[1], V.shape[1]
    Y = np.empty((rows, outputs, steps))
    for b in range(rows):
        dv, v = device[b], V[record[b]]
        x = x0[b].copy()
        for k in range(steps):
            Y[b, :, k] = C[dv] @ x + d[dv] * v[k]
            if k < steps - 1:
                slope = v[k + 1] - v[k] if foh else 0.0
                x = Phi[dv] @ x + g_u[dv] * v[k] + g_d[dv] * slope
    return Y


def batch(rows, outputs, seed):
    rng = np.random.default_rng(seed)
    devices, records, steps = 3, 2, 50
    Phi = 0.9 * np.eye(2) + 0.05 * rng.standard_normal((devices, 2, 2))
    g_u, g_d = rng.standard_normal((devices, 2)), rng.standard_normal((devices, 2))
    C, d = rng.standard_normal((devices, outputs, 2)), rng.standard_normal((devices, outputs))
    V = rng.standard_normal((records, steps))
    x0 = rng.standard_normal((rows, 2))
    device = rng.integers(0, devices, rows)
    record = rng.integers(0, records, rows)
    return Phi, g_u, g_d, C, d, V, x0, device, record


def run(Phi, g_u, g_d, C, d, V, foh, x0, device, record, time=None):
    Y = np.full((len(device), C.shape[1], V.shape[1]), np.nan)
    status = np.full(len(device), -1, dtype=np.int64)
    t = np.empty(0) if time is None else time
    linear_outputs(Phi, g_u, g_d, C, d, V, foh, x0, device, record, t, 1e-9, status, Y)
    return Y, status


@pytest.mark.parametrize("rows", [1, 3, 4, 5, 8, 11])
@pytest.mark.parametrize("outputs", [1, 3])
@pytest.mark.parametrize("foh", [False, True])
def test_every_row_matches_its_own_recursion(rows, outputs, foh):
    Phi, g_u, g_d, C, d, V, x0, device, record = batch(rows, outputs, seed=rows + 10 * outputs)
    Y, status = run(Phi, g_u, g_d, C, d, V, foh, x0, device, record)
    expected = reference(Phi, g_u, g_d, C, d, V, foh, x0, device, record)
    # Rounding differs (FMA contraction): to 1e-12 of the largest output.
    assert_allclose(Y, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    assert np.all(status == 0)


def test_a_speed_that_is_not_finite_flags_its_rows_only():
    Phi, g_u, g_d, C, d, V, x0, device, _ = batch(7, 1, seed=3)
    record = np.array([0, 0, 0, 1, 0, 0, 1])  # record 1 reaches rows 3 and 6
    V[1, 20] = np.inf
    _, status = run(Phi, g_u, g_d, C, d, V, False, x0, device, record)
    assert status.tolist() == [0, 0, 0, 1, 0, 0, 1]


def test_an_irregular_time_step_is_flagged_on_row_0():
    Phi, g_u, g_d, C, d, V, x0, device, record = batch(6, 1, seed=4)
    time = np.arange(V.shape[1]) * 1e-3
    time[30] += 1e-5
    _, status = run(Phi, g_u, g_d, C, d, V, True, x0, device, record, time)
    assert status.tolist() == [2, 0, 0, 0, 0, 0]
