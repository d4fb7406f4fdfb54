"""The full car: its symmetries and limits against the half car and closed forms.

References: the half car carrying half the body on one side (a symmetric
car on identical tracks does not roll), the roll mode of a body on rigid
wheels (its stiffness from the springs and the anti-roll bars, worked by
hand), the static tyre loads from statics, and an antisymmetric road that
neither heaves nor pitches a symmetric car.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import EHA, InputError
from emdamper.vehicle import Law
from emdamper.vehicle.full_car import FullCar
from emdamper.vehicle.full_ride import STATES, build_full_ride
from emdamper.vehicle.half_car import HalfCar, build_half_ride

CAR = FullCar(
    m_s=1200.0,
    I_x=450.0,
    I_y=1800.0,
    a=1.2,
    b=1.5,
    track_f=1.55,
    track_r=1.5,
    m_uf=45.0,
    m_ur=40.0,
    k_sf=28e3,
    k_sr=24e3,
    k_tf=200e3,
    k_tr=200e3,
    c_sf=1800.0,
    c_sr=1600.0,
    c_tf=50.0,
    k_arb_f=15e3,
    k_arb_r=5e3,
)
SIDE = HalfCar(
    m_s=600.0,
    I_y=900.0,
    a=1.2,
    b=1.5,
    m_uf=45.0,
    m_ur=40.0,
    k_sf=28e3,
    k_sr=24e3,
    k_tf=200e3,
    k_tr=200e3,
    c_sf=1800.0,
    c_sr=1600.0,
    c_tf=50.0,
)


def _response(model, inputs, s):
    # C (sI - A)^-1 B u for each output, at the complex frequencies s.
    n = model.A.shape[0]
    b = model.B @ inputs
    x = np.array([np.linalg.solve(z * np.eye(n) - model.A, b) for z in s])
    return {name: x @ C + (D @ inputs) for name, (C, D) in model.outputs.items()}


@pytest.mark.parametrize("element", [None, "eha"])
def test_a_symmetric_car_on_identical_tracks_is_the_half_car_of_one_side(element):
    law = Law("skyhook", 1500.0)
    device = EHA.parameters if element else None
    full = build_full_ride(CAR, device, law if element else None)
    half = build_half_ride(SIDE, device, device, law if element else None)
    s = 2j * np.pi * np.array([0.3, 1.3, 4.0, 11.0, 40.0])
    # Both front wheels on the front road, both rear on the rear one.
    front_full = _response(full, np.array([1.0, 1.0, 0.0, 0.0]), s)
    front_half = _response(half, np.array([1.0, 0.0]), s)
    rear_full = _response(full, np.array([0.0, 0.0, 1.0, 1.0]), s)
    rear_half = _response(half, np.array([0.0, 1.0]), s)
    pairs = [
        ("body_acceleration", "body_acceleration"),
        ("pitch_acceleration", "pitch_acceleration"),
        ("suspension_deflection", "suspension_deflection"),
        ("suspension_deflection_rear_right", "suspension_deflection_rear"),
        ("dynamic_tyre_load_front_right", "dynamic_tyre_load"),
        ("actuator_force_rear_left", "actuator_force_rear"),
    ]
    for mine, theirs in pairs:
        for got, expected in ((front_full, front_half), (rear_full, rear_half)):
            assert_allclose(got[mine], expected[theirs], rtol=1e-10, atol=1e-12, err_msg=mine)
        assert np.max(np.abs(front_full["roll_acceleration"])) < 1e-9
    assert full.lags == (0.0, 0.0, CAR.wheelbase, CAR.wheelbase)
    assert full.state_names[: len(STATES)] == STATES


def test_an_antisymmetric_road_rolls_the_car_and_neither_heaves_nor_pitches_it():
    model = build_full_ride(CAR, None)
    s = 2j * np.pi * np.array([0.5, 2.0, 9.0])
    out = _response(model, np.array([1.0, -1.0, 1.0, -1.0]), s)
    assert np.max(np.abs(out["body_acceleration"])) < 1e-9
    assert np.max(np.abs(out["pitch_acceleration"])) < 1e-9
    assert np.min(np.abs(out["roll_acceleration"])) > 1e-3
    assert_allclose(out["suspension_deflection"], -out["suspension_deflection_front_right"])

    # Slowly, the body rolls as statics say: an axle's roads rolled by
    # (z_l - z_r) / t ask the body for that roll, the other axle for none,
    # and it takes the share of the asking axle's roll stiffness (springs
    # and bar, k_s t^2 / 2 + k_arb, in series with the tyres', k_t t^2 / 2).
    # So the roll acceleration per road speed is j omega share / t.
    def axle(k_s, k_arb, k_t, t):
        return 1 / (1 / (k_s * t**2 / 2 + k_arb) + 1 / (k_t * t**2 / 2))

    K_f = axle(CAR.k_sf, CAR.k_arb_f, CAR.k_tf, CAR.track_f)
    K_r = axle(CAR.k_sr, CAR.k_arb_r, CAR.k_tr, CAR.track_r)
    slow = 2j * np.pi * np.array([0.002])
    for inputs, track, share in (
        ([0.5, -0.5, 0.0, 0.0], CAR.track_f, K_f / (K_f + K_r)),
        ([0.0, 0.0, 0.5, -0.5], CAR.track_r, K_r / (K_f + K_r)),
    ):
        roll = _response(model, np.array(inputs), slow)["roll_acceleration"][0]
        assert roll.imag == pytest.approx(abs(slow[0]) * share / track, rel=1e-3)
        assert abs(roll.real) < 1e-3 * roll.imag


def test_the_roll_mode_on_rigid_wheels_has_the_springs_and_bars_stiffness():
    # Wheels held by tyres of 1e12 N/m, no dampers: the body's roll mode
    # is sqrt(K / I_x) with K = sum over axles of k_s t^2 / 2 + k_arb.
    stiff = FullCar(
        **{
            **{k: getattr(CAR, k) for k in ("m_s", "I_x", "I_y", "a", "b", "track_f", "track_r")},
            "m_uf": 45.0,
            "m_ur": 40.0,
            "k_sf": 28e3,
            "k_sr": 24e3,
            "k_tf": 1e12,
            "k_tr": 1e12,
            "k_arb_f": 15e3,
            "k_arb_r": 5e3,
        }
    )
    K = 28e3 * 1.55**2 / 2 + 15e3 + 24e3 * 1.5**2 / 2 + 5e3
    omega = math.sqrt(K / stiff.I_x)
    poles = np.linalg.eigvals(build_full_ride(stiff, None).A)
    slow = np.sort(np.abs(poles.imag[poles.imag > 0]))[:3]
    assert np.min(np.abs(slow - omega)) < 1e-6 * omega
    # Without the bars the roll mode is the springs' alone.
    bare = build_full_ride(FullCar(**{**stiff.__dict__, "k_arb_f": 0.0, "k_arb_r": 0.0}), None)
    slow = np.abs(np.linalg.eigvals(bare.A).imag)
    roll = math.sqrt((28e3 * 1.55**2 / 2 + 24e3 * 1.5**2 / 2) / stiff.I_x)
    assert np.min(np.abs(slow - roll)) < 1e-6 * roll


def test_the_static_loads_are_statics_and_a_corner_takes_its_own_element():
    g = 9.80665
    front, _, rear, _ = CAR.static_loads
    assert front == pytest.approx(1200 * g * 1.5 / 2.7 / 2 + 45 * g, rel=1e-14)
    assert rear == pytest.approx(1200 * g * 1.2 / 2.7 / 2 + 40 * g, rel=1e-14)
    assert sum(CAR.static_loads) == pytest.approx((1200 + 2 * 45 + 2 * 40) * g, rel=1e-14)
    viscous = Law("viscous", 800.0)
    mixed = build_full_ride(CAR, [EHA, None, "ideal", None], [viscous, Law(), viscous, Law()])
    assert [name for name in mixed.state_names if name.startswith("absorber_")] == [
        "absorber_delta_front_left",
        "absorber_v_eq_front_left",
    ]
    assert mixed.commands is not None and mixed.commands.names == ("command", "command_rear_left")
    with pytest.raises(InputError, match="give one for the car or four"):
        build_full_ride(CAR, [EHA, EHA])
    with pytest.raises(InputError, match="I_x"):
        FullCar(**{**CAR.__dict__, "I_x": 0.0})


@pytest.mark.parametrize("element", ["ideal", "eha"])
def test_each_command_enters_as_its_corners_law_does(element):
    # The commands' columns (for controller design and limited runs)
    # against the loop itself: a feedback law of one unit on the first state
    # at corner i changes A by B_u[:, i] in that state's column.
    device = "ideal" if element == "ideal" else EHA.parameters
    zero = build_full_ride(CAR, device)
    n = zero.A.shape[0]
    unit = (1.0,) + (0.0,) * (n - 1)
    for i in range(4):
        laws = [Law("feedback", row=unit if j == i else (0.0,) * n) for j in range(4)]
        probe = build_full_ride(CAR, device, laws)
        assert_allclose(probe.A[:, 0] - zero.A[:, 0], zero.commands.B[:, i], rtol=1e-12, atol=1e-12)
        for name, (C, _) in zero.outputs.items():
            change = probe.outputs[name][0][0] - C[0]
            assert change == pytest.approx(zero.commands.outputs[name][i], abs=1e-12), name
