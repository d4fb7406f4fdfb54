"""Checking an identified device against the device that made its data."""

from __future__ import annotations

import math

from numpy.testing import assert_allclose

NAMES = ("m_eq", "c_eq", "c_1", "c_m", "k_m")


def assert_recovered(result, truth, rtol):
    """Every fitted parameter within ``rtol`` of the truth; an infinite ``c_1`` exactly."""
    for name in NAMES:
        true, got = getattr(truth, name), getattr(result.parameters, name)
        if math.isinf(true):
            assert math.isinf(got), name
        else:
            assert_allclose(got, true, rtol=rtol, err_msg=name)
