"""Controllers designed and run on the full car.

References: the design model without the road's warp against the full
model on identical tracks (the same responses, exactly), the half car of
one side (a symmetric full car's LQR with the weights that make its cost
twice the half car's gives the half car's closed loop, exactly), the
two-Riccati H2 design against the LQG one, and mirror symmetry.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import EHA
from emdamper.control.controller import closed_loop
from emdamper.control.hinf import hinf
from emdamper.control.lqg import h2, lqg
from emdamper.control.lqr import lqr
from emdamper.control.margins import stability_margins
from emdamper.control.plant import generalized_plant
from emdamper.vehicle.full_car import full_car
from emdamper.vehicle.full_ride import build_full_ride
from emdamper.vehicle.half_car import half_car
from emdamper.vehicle.metrics import ride_metrics

CAR = full_car("passenger-full")
HALF = {
    "body_acceleration": 1.0,
    "pitch_acceleration": 0.5,
    "suspension_deflection": 1e4,
    "tyre_deflection": 1e5,
    "actuator_force": 1e-6,
}
SENSORS = (
    "body_acceleration",
    *(f"suspension_deflection{s}" for s in ("", "_front_right", "_rear_left", "_rear_right")),
)


def _response(A, B, C, s):
    return np.array([C @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B) for z in s])


def test_the_design_model_leaves_out_the_warp_and_is_exact_on_identical_tracks():
    plant = generalized_plant(CAR, EHA.parameters)
    model = plant.model
    assert "tyre_deflection_rear_right" not in plant.states
    assert len(plant.states) == model.A.shape[0] - 1
    # No pole at the origin any more: the car's poles, the warp's aside.
    assert_allclose(
        np.sort_complex(np.linalg.eigvals(plant.A)),
        np.sort_complex(model.poles()),
        rtol=1e-9,
        atol=1e-9,
    )
    s = 2j * np.pi * np.array([0.4, 1.5, 6.0, 12.0])
    for columns in ([0, 1], [2, 3]):  # each axle's road, on both tracks
        b_full = model.B[:, columns].sum(axis=1)
        b_plant = plant.B_w[:, columns].sum(axis=1)
        for name in ("suspension_deflection_rear_right", "dynamic_tyre_load", "pitch_acceleration"):
            C_full, D_full = model.outputs[name]
            C, D_w, _ = plant.outputs[name]
            expected = _response(model.A, b_full, C_full, s) + D_full[columns].sum()
            got = _response(plant.A, b_plant, C, s) + D_w[columns].sum()
            assert_allclose(got, expected, rtol=1e-9, err_msg=name)
    # The commands reach it as they reach the car.
    for i in range(4):
        C_full, _ = model.outputs["suspension_deflection_front_right"]
        C, _, D_u = plant.outputs["suspension_deflection_front_right"]
        assert_allclose(
            _response(plant.A, plant.B_u[:, i], C, s) + D_u[i],
            _response(model.A, model.commands.B[:, i], C_full, s),
            rtol=1e-9,
        )
    # Each corner's machine speed is its absorber's v_eq.
    for suffix, place in (("", "front_left"), ("_rear_right", "rear_right")):
        row = plant.sensors["machine_speed" + suffix][0]
        assert row[plant.states.index(f"absorber_v_eq_{place}")] == 1.0 and row.sum() == 1.0
    assert plant.disturbances == (
        "road_speed",
        "road_speed_front_right",
        "road_speed_rear_left",
        "road_speed_rear_right",
    )


def test_a_symmetric_cars_lqr_is_the_half_cars_on_its_side():
    # Weights that make the full car's cost twice the half car's for a
    # symmetric motion (the body's accelerations weighted twice, each corner
    # once): its symmetric law is the half car's, and so is its ride.
    full_weights = {**HALF, "body_acceleration": 2.0, "pitch_acceleration": 1.0}
    full = lqr(generalized_plant(CAR, EHA.parameters), full_weights)
    side = half_car("passenger-half")
    half = lqr(generalized_plant(side, EHA.parameters), HALF)
    got = ride_metrics(closed_loop(full, CAR, EHA.parameters), "C", 20.0)
    expected = ride_metrics(closed_loop(half, side, EHA.parameters), "C", 20.0)
    for name in (
        "body_acceleration_rms",
        "suspension_deflection_rms",
        "actuator_force_rms",
        "dynamic_tyre_load_rms",
    ):
        assert getattr(got, name) == pytest.approx(getattr(expected, name), rel=1e-8), name
    assert got.other_rms["actuator_force_rear_right"] == pytest.approx(
        expected.other_rms["actuator_force_rear"], rel=1e-8
    )
    assert got.mean_power_load == pytest.approx(2 * expected.mean_power_load, rel=1e-8)
    # Mirror symmetry: the left and right loops have the same margins.
    margins = stability_margins(full, CAR, EHA.parameters)
    assert margins.phase_margin_deg[0] == pytest.approx(margins.phase_margin_deg[1], rel=1e-6)
    assert margins.phase_margin_deg[2] == pytest.approx(margins.phase_margin_deg[3], rel=1e-6)


def test_lqg_and_h2_agree_on_the_full_car_and_run_on_two_tracks():
    plant = generalized_plant(CAR, EHA.parameters)
    estimated = lqg(plant, HALF, SENSORS)
    optimal = h2(plant, HALF, SENSORS)
    assert_allclose(
        optimal.gain, estimated.gain, rtol=1e-8, atol=1e-8 * np.abs(estimated.gain).max()
    )
    assert optimal.cost == pytest.approx(estimated.cost, rel=1e-8)
    loop = closed_loop(estimated, CAR, EHA.parameters)
    assert loop.stable()
    # The controller's states take no part in the road's warp.
    assert np.max(np.abs(loop.warp @ loop.A)) < 1e-9 * np.max(np.abs(loop.A))
    identical = ride_metrics(loop, "C", 20.0)
    coherent = ride_metrics(loop, "C", 20.0, coherence="isotropic")
    passive = ride_metrics(build_full_ride(CAR, EHA.parameters), "C", 20.0)
    assert identical.body_acceleration_rms < passive.body_acceleration_rms
    assert (
        np.isfinite(coherent.other_rms["roll_acceleration"])
        and coherent.other_rms["roll_acceleration"] > 0
    )
    assert set(coherent.other_means) >= {"mean_power_harvestable_rear_left"}


def test_an_h_infinity_controller_runs_stable_on_the_full_car():
    plant = generalized_plant(CAR, EHA.parameters)
    controller = hinf(plant, HALF, SENSORS)
    loop = closed_loop(controller, CAR, EHA.parameters)
    assert loop.stable()
    metrics = ride_metrics(loop, "C", 20.0, coherence="isotropic")
    assert np.isfinite(metrics.body_acceleration_rms)
