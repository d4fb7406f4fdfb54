"""A semi-active machine in time runs: the command clipped to what a shunt can absorb.

References: the clip's own definition checked sample by sample (the machine
never gives power to the motion; its force never exceeds the short-circuit
damping times its speed), and a law that is passive already, which the clip
must leave exactly as it is.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import EHA, InputError
from emdamper.control import DEFAULT_WEIGHTS, closed_loop, generalized_plant, lqg, lqr
from emdamper.simulation import Limits
from emdamper.vehicle import Law, build_ride, quarter_car, random_road, simulate_ride

CAR = quarter_car("passenger")
ROAD = random_road("C", 20.0, 30.0, 1e-3, seed=5, n_band=(1e-4, 5.0))


@pytest.mark.parametrize("c_max", [math.inf, 800.0])
def test_a_semi_active_lqr_only_takes_power_and_within_its_damping(c_max):
    model = closed_loop(lqr(generalized_plant(CAR, EHA, "absorber"), DEFAULT_WEIGHTS), CAR, EHA)
    active = simulate_ride(model, ROAD)
    semi = simulate_ride(model, ROAD, limits=Limits(semi_active=c_max))
    harvest, force = semi.power["harvest"], semi.signals["actuator_force"]
    scale = np.max(np.abs(active.power["harvest"]))
    assert np.min(harvest) >= -1e-12 * scale  # never motoring
    assert np.min(active.power["harvest"]) < -0.1 * scale  # the active design does motor
    if math.isfinite(c_max):  # |F| <= c |v_eq|  <=>  F^2 <= c (-F v_eq)
        assert np.all(force**2 <= c_max * harvest * (1 + 1e-9) + 1e-9)
        assert np.max(force**2 / np.maximum(c_max * harvest, 1e-300)) > 0.99  # it binds
    # A clipped command keeps less of the ride the active design gave.
    assert semi.rms(settle=5.0)["actuator_force"] < active.rms(settle=5.0)["actuator_force"]


def test_a_passive_law_is_left_as_it_is():
    # F_a = -c_a v_eq is a damping already: below the bound, the clip is idle.
    model = build_ride(CAR, EHA, Law("viscous", 600.0, closure="machine"))
    free = simulate_ride(model, ROAD, limits=Limits(force=1e9))
    semi = simulate_ride(model, ROAD, limits=Limits(force=1e9, semi_active=601.0))
    for key in ("body_acceleration", "actuator_force", "suspension_deflection"):
        assert_allclose(
            semi.signals[key],
            free.signals[key],
            rtol=0,
            atol=1e-12 * np.max(np.abs(free.signals[key])),
            err_msg=key,
        )
    # A bound below the law's damping binds wherever the machine moves: the
    # law asks -600 v_eq, the shunt gives -300 v_eq, so F^2 = 300 (-F v_eq).
    tight = simulate_ride(model, ROAD, limits=Limits(semi_active=300.0))
    force, harvest = tight.signals["actuator_force"], tight.power["harvest"]
    assert_allclose(force**2, 300.0 * harvest, rtol=1e-9, atol=1e-12 * np.max(force**2))
    assert tight.rms(settle=5.0)["actuator_force"] < free.rms(settle=5.0)["actuator_force"]


def test_an_lqg_runs_in_time_with_limits_as_without():
    # The joint open loop of the car and the controller's states: a limit
    # never reached changes nothing, a tight one holds.
    plant = generalized_plant(CAR, EHA, "absorber")
    sensors = ("body_acceleration", "suspension_deflection", "machine_speed")
    model = closed_loop(lqg(plant, DEFAULT_WEIGHTS, sensors), CAR, EHA)
    free = simulate_ride(model, ROAD).rms(settle=5.0)
    loose = simulate_ride(model, ROAD, limits=Limits(force=1e7)).rms(settle=5.0)
    for key in ("body_acceleration", "suspension_deflection", "actuator_force"):
        assert_allclose(loose[key], free[key], rtol=5e-4, err_msg=key)
    tight = simulate_ride(model, ROAD, limits=Limits(force=120.0))
    assert np.max(np.abs(tight.signals["actuator_force"])) == pytest.approx(120.0, rel=1e-12)


def test_a_bad_semi_active_bound_is_refused_by_name():
    for value in (-1.0, math.nan):
        with pytest.raises(InputError, match=r"semi_active = .* N s/m"):
            Limits(semi_active=value)
    assert Limits(semi_active=10.0).active and not Limits().active
