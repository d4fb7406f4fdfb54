"""The device core's kernels: the plain Python route and numba's compilation agree.

The same functions run both ways (``emdamper._jit``): as plain Python for a
few devices, compiled for batches. The two differ only where the maths
library's ``cbrt``, ``arccos`` and ``cos`` round differently (an ulp), so the
check is to 1e-12 relative, with the same NaN pattern (the same branches).
"""

import dataclasses
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from emdamper import ROT, Parameters, features
from emdamper._kernels import FEATURE_COLUMNS, KERNELS

ROWS = 5000


def _both(name, *args, out_shapes):
    results = []
    for route in (KERNELS.plain(name), KERNELS.compiled(name)):
        outs = [np.empty(shape, dtype=dtype) for shape, dtype in out_shapes]
        route(*args, *outs)
        results.append(outs)
    return results


def _agree(plain, compiled):
    for a, b in zip(plain, compiled, strict=True):
        assert_array_equal(np.isnan(a), np.isnan(b))
        assert_allclose(a, b, rtol=1e-12, atol=0.0, equal_nan=True)


@pytest.fixture(scope="module")
def rng():
    return np.random.default_rng(20261218)


def _coefficients(rng, columns):
    # Signs and magnitudes over ten decades: roots of every kind and spread.
    return np.ascontiguousarray(
        rng.normal(size=(ROWS, columns)) * 10 ** rng.uniform(-5, 5, (ROWS, columns))
    )


@pytest.mark.parametrize("size", [2, 3, 4])
def test_real_roots_routes_agree(rng, size):
    rows = _coefficients(rng, size)
    plain, compiled = _both("real_roots", rows, out_shapes=[((ROWS, size - 1), float)])
    _agree(plain, compiled)
    assert np.isfinite(plain[0]).sum() > ROWS // 2  # real roots were found, not only NaN


def test_device_features_routes_agree(rng):
    # Random devices over decades (both closures' c_t rows alike): every
    # column, the NaN pattern included, is the same both ways.
    from emdamper.network import transfer_function

    n = ROWS
    p = Parameters(
        m_eq=10 ** rng.uniform(-2, 2, n),
        c_eq=10 ** rng.uniform(0, 4, n),
        c_1=np.where(rng.uniform(size=n) < 0.3, np.inf, 10 ** rng.uniform(2, 6, n)),
        c_m=10 ** rng.uniform(-1, 3, n),
        k_m=10 ** rng.uniform(3, 9, n),
    )
    rows = []
    for quantity, gain in (("H_a", 0.0), ("H_v", 0.0), ("c_t", 1500.0)):
        tf = transfer_function(p, quantity, gain)
        rows += [np.ascontiguousarray(tf.numerator), np.ascontiguousarray(tf.denominator)]
    mk = p.m_eq * p.k_m
    imaginary = (p.m_eq * (p.c_m**2 - mk), p.k_m * (mk - p.c_eq**2))
    shapes = [((n, len(FEATURE_COLUMNS)), float)]
    plain, compiled = _both("device_features", *rows, *imaginary, out_shapes=shapes)
    _agree(plain, compiled)
    assert np.isfinite(plain[0][:, 0]).sum() > n // 10  # resonances were found


def test_rational_on_imaginary_axis_routes_agree_exactly(rng):
    # No transcendental function inside: the same operations, the same bits.
    coefficients = np.ascontiguousarray(np.abs(rng.normal(size=(40, 6))))
    omega = np.logspace(-2, 4, 301)
    shapes = [((40, omega.size), complex)]
    plain, compiled = _both("rational_on_imaginary_axis", coefficients, omega, out_shapes=shapes)
    assert_array_equal(plain[0], compiled[0])


def test_plain_route_is_quiet_on_division_by_zero():
    # Compiled with numpy's error model, 0/0 is NaN without a word; so is the plain route.
    out = np.empty((1, 1))
    with np.errstate(all="raise"):
        KERNELS.plain("real_roots")(np.zeros((1, 2)), out)
    assert np.isnan(out[0, 0])


def test_pick_switches_at_the_threshold(monkeypatch):
    small = KERNELS.small["device_features"]
    assert KERNELS.pick("device_features", small) is KERNELS.plain("device_features")
    assert KERNELS.pick("device_features", small + 1) is KERNELS.compiled("device_features")
    # A mutation run asks for plain Python throughout (numba cannot compile
    # mutmut's rewritten functions).
    monkeypatch.setenv("EMDAMPER_PLAIN_KERNELS", "1")
    assert KERNELS.pick("device_features", 10**9) is KERNELS.plain("device_features")


def test_features_of_one_device_equal_its_features_in_a_batch():
    # One device takes the plain route, a batch of 200 the compiled one.
    one = features(ROT.parameters, 2000.0)
    lumped = ROT.parameters.as_dict()
    batch = features(Parameters(**{k: np.full(200, v) for k, v in lumped.items()}), 2000.0)
    compared = 0
    for field in dataclasses.fields(one):
        value = getattr(one, field.name)
        if isinstance(value, float):
            assert_allclose(getattr(batch, field.name), value, rtol=1e-12, err_msg=field.name)
            compared += 1
    assert compared >= 15


def test_features_of_one_device_do_not_import_numba():
    code = (
        "import sys\n"
        "from emdamper import ROT, features, frequency_grid, response\n"
        "features(ROT.parameters, 2000.0)\n"
        "response(ROT.parameters, 'c_t', frequency_grid(), c_a=2000.0)\n"
        "print('numba' in sys.modules)\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "False"
