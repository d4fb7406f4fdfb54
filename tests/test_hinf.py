"""H-infinity output feedback: the verified bisection, its norm, and what it does on the device.

References: python-control's ``linfnorm`` (SLICOT AB13DD) for the norm,
and python-control's ``hinfsyn`` (SLICOT SB10AD) on the unscaled absorber
plant, where its controller reaches the gamma it reports.
"""

import sys

import control as ct
import numpy as np
import pytest

from emdamper import EHA, InputError
from emdamper.control import DEFAULT_WEIGHTS, closed_loop, generalized_plant, h2
from emdamper.control.hinf import hinf, hinf_norm
from emdamper.control.lqg import blocks, design_loop
from emdamper.vehicle import quarter_car, ride_metrics

CAR = quarter_car("passenger")
SENSORS = ("body_acceleration", "suspension_deflection")


def test_the_norm_is_python_controls_linfnorm():
    plant = generalized_plant(CAR, EHA, "absorber")
    b = blocks(plant, DEFAULT_WEIGHTS, SENSORS)
    loop = design_loop(b, h2(plant, DEFAULT_WEIGHTS, SENSORS).system)
    norm, where = hinf_norm(loop)
    reference, omega = ct.linfnorm(ct.ss(*loop))
    assert norm == pytest.approx(reference, rel=1e-7)
    assert where == pytest.approx(omega / (2 * np.pi), rel=1e-3)


@pytest.fixture(scope="module")
def absorber_design():
    plant = generalized_plant(CAR, EHA, "absorber")
    return plant, hinf(plant, DEFAULT_WEIGHTS, SENSORS)


def test_gamma_bounds_the_loops_norm_and_is_python_controls_optimum(absorber_design):
    plant, controller = absorber_design
    b = blocks(plant, DEFAULT_WEIGHTS, SENSORS)
    loop = design_loop(b, controller.system)
    norm = float(ct.linfnorm(ct.ss(*loop))[0])
    assert norm <= controller.gamma * (1 + 1e-9)
    assert norm > controller.gamma * (1 - 2e-3)  # the bisection's tolerance
    # hinfsyn on the unscaled problem: its controller reaches its gamma
    # here, so that gamma is an achieved optimum to compare with.
    p, m = len(SENSORS), 1
    P = ct.ss(
        b.A,
        np.hstack([b.B1, b.B2]),
        np.vstack([b.C1, b.C2]),
        np.block([[np.zeros((b.C1.shape[0], b.B1.shape[1])), b.D12], [b.D21, np.zeros((p, m))]]),
    )
    _, CL, gamma, _ = ct.hinfsyn(P, p, m)
    reached = float(ct.linfnorm(CL)[0])
    assert reached == pytest.approx(gamma, rel=1e-4)
    assert controller.gamma == pytest.approx(reached, rel=1e-2)
    # ...and no better than the worst case the H2 optimum leaves.
    h2_loop = design_loop(b, h2(plant, DEFAULT_WEIGHTS, SENSORS).system)
    assert controller.gamma < hinf_norm(h2_loop)[0]


def test_an_ideal_actuator_hinf_design_destabilises_the_absorber_the_aware_one_does_not(
    absorber_design,
):
    _, aware = absorber_design
    ideal = hinf(generalized_plant(CAR, EHA, "ideal"), DEFAULT_WEIGHTS, SENSORS)
    assert ideal.stable and closed_loop(ideal, CAR, "ideal").stable()
    on_device = closed_loop(ideal, CAR, EHA)
    assert not on_device.stable()
    assert all(10.0 < mode["frequency_hz"] < 30.0 for mode in on_device.unstable_modes())
    loop = closed_loop(aware, CAR, EHA)
    assert loop.stable() and ride_metrics(loop, "C", 20.0).stable


def test_a_comfort_weighted_hinf_design_runs_the_wk_filter_in_the_controller():
    weights = dict(DEFAULT_WEIGHTS)
    weights["weighted_body_acceleration"] = weights.pop("body_acceleration")
    plant = generalized_plant(CAR, EHA, "absorber", comfort=True)
    controller = hinf(plant, weights, SENSORS)
    assert controller.system[0].shape[0] == len(plant.states)
    assert closed_loop(controller, CAR, EHA).stable()


def test_hinf_says_what_it_needs(monkeypatch):
    plant = generalized_plant(CAR, EHA, "absorber")
    with pytest.raises(InputError, match=r"tolerance = 0\.5"):
        hinf(plant, DEFAULT_WEIGHTS, SENSORS, tolerance=0.5)
    monkeypatch.setitem(sys.modules, "slycot", None)
    with pytest.raises(
        InputError, match=r'needs the slycot package: pip install "emdamper\[hinf\]"'
    ):
        hinf(plant, DEFAULT_WEIGHTS, SENSORS)
