"""Handling manoeuvres: each history against its definition, worked by hand.

References: ISO 4138 (steady cornering), ISO 7401 (step steer), FMVSS 126
after NHTSA's procedure (sine with dwell: 0.7 Hz, 500 ms at the second
peak), and the half-cosine ramp's own closed form.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import InputError
from emdamper.vehicle.handling import (
    braking,
    combined,
    sine_with_dwell,
    steady_cornering,
    step_steer,
)

DT = 1e-3


def _at(m, t, which="lateral"):
    return getattr(m, which)[round(t / DT)]


def test_steady_cornering_ramps_to_its_level_and_holds_it():
    m = steady_cornering(4.0, 5.0, DT, ramp=1.0, start=0.5)
    assert _at(m, 0.4) == 0.0 and _at(m, 0.5) == 0.0
    assert _at(m, 1.0) == pytest.approx(2.0, rel=1e-12)  # half way up the half-cosine
    assert_allclose(m.lateral[round(1.5 / DT) :], 4.0, rtol=0, atol=1e-12)
    assert np.all(np.diff(m.lateral) >= 0)
    # Its slope is largest mid-ramp, pi A / (2 T), and zero at both ends.
    slope = np.diff(m.lateral) / DT
    assert slope.max() == pytest.approx(math.pi * 4.0 / 2.0, rel=1e-5)
    # (the first and last steps' slopes are of order dt times the largest)
    assert slope[round(0.5 / DT)] < 1e-2 * slope.max()
    assert slope[round(1.5 / DT) - 1] < 1e-2 * slope.max()
    assert not m.longitudinal.any()


def test_a_step_steer_rises_in_its_rise_time():
    m = step_steer(-3.0, 3.0, DT, rise=0.2, start=1.0)
    assert _at(m, 1.1) == pytest.approx(-1.5, rel=1e-12)
    assert _at(m, 1.2) == pytest.approx(-3.0, rel=1e-12)
    # 10 % to 90 %: x = acos(0.8)/pi to acos(-0.8)/pi of the rise time.
    ten, ninety = (np.argmax(np.abs(m.lateral) >= f * 3.0) * DT for f in (0.1, 0.9))
    expected = 0.2 * (math.acos(-0.8) - math.acos(0.8)) / math.pi
    assert ninety - ten == pytest.approx(expected, abs=2 * DT)


def test_the_sine_with_dwell_holds_its_second_peak_for_the_dwell():
    A, f, dwell, t0 = 6.0, 0.7, 0.5, 1.0
    m = sine_with_dwell(A, DT, f, dwell, t0, settle=2.0)
    T = 1 / f
    assert m.time[-1] == pytest.approx(t0 + T + dwell + 2.0, abs=DT)
    assert _at(m, t0 + T / 4) == pytest.approx(A, rel=1e-5)  # first peak
    assert _at(m, t0 + T / 2) == pytest.approx(0.0, abs=A * 2 * math.pi * f * DT)
    held = (m.time >= t0 + 0.75 * T + DT) & (m.time <= t0 + 0.75 * T + dwell - DT)
    assert_allclose(m.lateral[held], -A, rtol=0, atol=0)
    assert held.sum() * DT == pytest.approx(dwell, abs=3 * DT)
    after = m.time >= t0 + T + dwell
    assert not m.lateral[after].any()
    # Continuous: no step larger than the sine's own slope allows.
    assert np.max(np.abs(np.diff(m.lateral))) <= 2 * math.pi * f * A * DT * (1 + 1e-9)
    assert m.lateral.min() == -A and m.lateral.max() == pytest.approx(A, rel=1e-5)


def test_braking_builds_holds_and_releases():
    m = braking(7.0, 4.0, DT, build=0.3, start=0.5, hold=1.0)
    assert _at(m, 0.5, "longitudinal") == 0.0
    assert_allclose(m.longitudinal[round(0.8 / DT) : round(1.8 / DT)], -7.0, rtol=0, atol=1e-12)
    assert_allclose(m.longitudinal[round(2.1 / DT) :], 0.0, rtol=0, atol=1e-12)
    held = braking(7.0, 4.0, DT)
    assert held.longitudinal[-1] == -7.0 and not held.lateral.any()
    turn = combined(steady_cornering(4.0, 4.0, DT), held)
    assert_allclose(turn.lateral, steady_cornering(4.0, 4.0, DT).lateral, rtol=0, atol=0)
    assert_allclose(turn.longitudinal, held.longitudinal, rtol=0, atol=0)


def test_bad_manoeuvres_are_refused_by_name():
    with pytest.raises(InputError, match="lateral"):
        steady_cornering(math.nan, 1.0, DT)
    with pytest.raises(InputError, match="ramp"):
        steady_cornering(1.0, 1.0, DT, ramp=-1.0)
    with pytest.raises(InputError, match="frequency"):
        sine_with_dwell(1.0, DT, frequency=0.0)
    with pytest.raises(InputError, match="must share their time samples"):
        combined(steady_cornering(1.0, 1.0, DT), braking(1.0, 2.0, DT))
