"""The features' small algebra, worked by hand on polynomials with known roots.

``emdamper._kernels`` finds each feature where a polynomial in ``u = omega^2``
falls through zero, and drops the rounding noise of sums that cancel. These
tests call its plain-Python helpers (the same functions numba compiles) on
cubics and sums whose answers are known in closed form.
"""

import numpy as np
import pytest

from emdamper._kernels import MAGNITUDE, _best, _sum, _value

EPS = np.finfo(float).eps

# 1 / |den(j omega)| with den = [1, 0.1, 2]: |den|^2 = (2 - u)^2 + 0.01 u, so
# the value is largest at u = 2, then u = 1 (1.01), then u = 3 (1.03).
NUM = np.array([0.0, 0.0, 1.0])
DEN = np.array([1.0, 0.1, 2.0])


def test_the_best_maximum_is_a_root_where_the_cubic_falls():
    # -(u - 1)(u - 2)(u - 3) falls through 1 and 3 and rises through 2: u = 2
    # is a minimum of the function it is the derivative of, although the value
    # there is the largest. The best maximum is u = 1 (1 / sqrt(1.01)).
    u, value = _best(-1.0, 6.0, -11.0, 6.0, MAGNITUDE, NUM, DEN)
    assert u == pytest.approx(1.0, rel=1e-14)
    assert value == pytest.approx(1.0 / np.sqrt(1.01), rel=1e-14)


def test_a_root_at_zero_is_no_interior_maximum():
    # -u (u - 1)(u - 2) falls through 0 and 2: u = 0 is the static end, not a
    # peak, although 1 / |den| is larger there (1 / sqrt(0.25) against 2.27).
    den = np.array([1.0, 0.1, 0.5])
    u, value = _best(-1.0, 3.0, -2.0, 0.0, MAGNITUDE, NUM, den)
    assert u == pytest.approx(2.0, rel=1e-14)
    assert value == pytest.approx(1.0 / np.sqrt(2.27), rel=1e-14)


def test_no_falling_root_gives_nan():
    # u^3 + u has no positive root at all.
    u, value = _best(1.0, 0.0, 1.0, 0.0, MAGNITUDE, NUM, DEN)
    assert np.isnan(u) and np.isnan(value)


@pytest.mark.parametrize(
    ("terms", "zero"),
    [
        # 1 - 3 + (2 + 24 eps): the total, 24 eps, is below 8 eps times the
        # sum of the terms' sizes (6), so it is rounding noise: exactly 0.
        ((1.0, -3.0, 2.0 + 24 * EPS), True),
        # 32 eps against terms of size 2 (noise level 16 eps) is not noise.
        ((1.0, -1.0, 32 * EPS), False),
        # An exact cancellation is 0 either way.
        ((0.5, -0.25, -0.25), True),
    ],
)
def test_a_sum_is_zero_exactly_where_it_is_rounding_noise(terms, zero):
    total = _sum(*terms)
    if zero:
        assert total == 0.0
    else:
        assert total == sum(terms) != 0.0


def test_a_two_term_sum_keeps_a_total_above_its_noise_level():
    assert _sum(1.0, -(1.0 - 2**-40)) == 2**-40
    # A total exactly at the noise level (2^-48 = 8 eps times 2) is noise.
    assert _sum(1.0 + 2**-49, -(1.0 - 2**-49)) == 0.0
    assert _sum(1.0, -1.0) == 0.0
    assert _sum(0.0, 0.0) == 0.0


@pytest.mark.parametrize(
    ("scale", "top"), [(1.0, 1.0), (1e200, 1.0), (1e-200, 1.0), (1.0, 1e200), (1.0, 1e-200)]
)
def test_a_magnitude_is_the_quotient_of_the_moduli_at_any_scale(scale, top):
    # |N(j w)| / |D(j w)| for N = [1, 2, 3] and D = [2, 1, 5] times a common
    # scale, at u = w^2 = 4: N = 3 - 4 + 4j, D = 5 - 8 + 2j. The squares of
    # 1e200 overflow and those of 1e-200 underflow: hypot takes over there.
    # The numerator alone scaled by ``top``: one square in range, one not.
    num, den = top * scale * np.array([1.0, 2.0, 3.0]), scale * np.array([2.0, 1.0, 5.0])
    expected = top * abs(complex(-1.0, 4.0)) / abs(complex(-3.0, 2.0))
    with np.errstate(over="ignore", under="ignore"):  # as the kernels run (see _jit)
        value = _value(MAGNITUDE, num, den, 4.0)
    assert value == pytest.approx(expected, rel=4 * EPS, abs=0.0)


def test_an_undamped_device_has_an_infinite_peak_and_no_phase_there():
    # m = 1 kg on k_m = 1e4 N/m with no damping: the force resonance sits on
    # the pole at exactly 100 rad/s, where the denominator is 0 and no phase
    # exists. One device runs the plain kernel, a batch the compiled one.
    import math

    from emdamper import Parameters, features

    for count in (1, 40):
        device = Parameters(m_eq=np.ones(count), c_eq=0.0, c_1=math.inf, c_m=0.0, k_m=1e4)
        f = features(device[0] if count == 1 else device)
        assert np.all(np.asarray(f.resonance_frequency_hz) == pytest.approx(100 / (2 * math.pi)))
        assert np.all(np.isinf(f.resonant_force_gain))
        assert np.all(np.isnan(f.phase_at_force_resonance_deg))
