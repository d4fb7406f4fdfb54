"""Threads: small calls stay serial, parallel ones give the same numbers, nothing spins idle."""

import os
import subprocess
import sys

import numba
import numpy as np
import pytest
from numpy.testing import assert_array_equal

from emdamper import ROT
from emdamper._jit import Parallel
from emdamper._threads import one_blas_thread
from emdamper.simulation import _kernels as simulation_kernels
from emdamper.simulation import simulate


def _row_sums(x, out):
    for i in numba.prange(x.shape[0]):
        total = 0.0
        for j in range(x.shape[1]):
            total += x[i, j] * (j + 1)
        out[i] = total


ROW_SUMS = Parallel(_row_sums, rows=lambda a: a[0].shape[0], work=lambda a: a[0].size, minimum=1000)


@pytest.fixture
def two_threads():
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has one thread on this machine")
    before = numba.get_num_threads()
    numba.set_num_threads(2)
    yield
    numba.set_num_threads(before)


def test_a_call_runs_in_parallel_only_with_rows_work_and_threads(two_threads):
    assert not ROW_SUMS.is_parallel(np.ones((1, 5000)), None)  # one row
    assert not ROW_SUMS.is_parallel(np.ones((10, 99)), None)  # 990 < 1000
    assert ROW_SUMS.is_parallel(np.ones((10, 100)), None)
    numba.set_num_threads(1)
    assert not ROW_SUMS.is_parallel(np.ones((10, 100)), None)


def test_the_serial_and_the_parallel_compilation_agree_to_the_bit(two_threads):
    x = np.random.default_rng(3).normal(size=(64, 50))
    expected = x @ np.arange(1.0, 51.0)
    serial, parallel = np.empty(64), np.empty(64)
    small = Parallel(_row_sums, rows=lambda a: a[0].shape[0], work=lambda a: 0, minimum=1)
    small(x, serial)
    ROW_SUMS(x, parallel)
    assert ROW_SUMS.is_parallel(x, parallel) and not small.is_parallel(x, serial)
    assert_array_equal(serial, parallel)
    np.testing.assert_allclose(parallel, expected, rtol=0, atol=1e-11)  # sums of ~1e3


def test_a_simulation_batch_is_the_same_on_either_route(two_threads, monkeypatch):
    # Four devices x 2000 samples is below the kernel's parallel threshold;
    # forced parallel, every sample must be the same to the bit.
    t = np.arange(2000) * 1e-3
    v = np.sin(2 * np.pi * 3.0 * t)[None, :] * np.array([[0.5], [1.0], [1.5], [2.0]])
    serial = simulate(ROT.parameters, t, v, outputs=["F", "v_eq"], energy=False)
    phi, y = np.empty((4, 2, 2)), np.empty((4, 2, 2000))  # the shapes of this call
    args = (phi, *[None] * 12, y)
    assert not simulation_kernels.linear_outputs.is_parallel(*args)
    monkeypatch.setattr(simulation_kernels.linear_outputs, "minimum", 0)
    assert simulation_kernels.linear_outputs.is_parallel(*args)
    parallel = simulate(ROT.parameters, t, v, outputs=["F", "v_eq"], energy=False)
    for name in ("F", "v_eq"):
        assert_array_equal(serial.signals[name], parallel.signals[name])
        assert np.ptp(serial.signals[name]) > 0


@pytest.mark.parametrize(("given", "expected"), [(None, "PASSIVE"), ("active", "active")])
def test_numba_waits_passively_unless_the_user_chose_a_policy(given, expected):
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    if given is not None:
        env["OMP_WAIT_POLICY"] = given
    code = (
        "import os, numpy as np\n"
        "from emdamper import ROT\n"
        "from emdamper.simulation import simulate\n"
        "t = np.arange(100) * 1e-3\n"
        "simulate(ROT.parameters, t, np.sin(t), outputs=['F'], energy=False)\n"
        "print(os.environ.get('OMP_WAIT_POLICY'))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == expected


def test_one_blas_thread_limits_blas_and_restores_the_limit():
    from threadpoolctl import threadpool_info, threadpool_limits

    def blas_threads():
        return {lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"}

    with threadpool_limits(limits=2, user_api="blas"):
        assert blas_threads() == {2}
        with one_blas_thread():
            assert blas_threads() == {1}
        assert blas_threads() == {2}
