"""The full car's stationary metrics, two tracks, time runs and handling.

References: the half car of one side (a symmetric car on identical tracks,
exactly), four quarter cars under a body that does not move (the corners
then decouple, whatever the tracks), the left-right decomposition of an
independent pair of tracks (identical plus antisymmetric, halved), the
4 x 4 cross-spectral matrix of the wheels' inputs summed on a fine grid
(an independent route of the output PSD), the closed-form steady roll angle
and load transfers of a car in a steady turn, and statics for braking.
"""

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import simpson

from emdamper import EHA, InputError
from emdamper.simulation.signals import Record
from emdamper.vehicle import Law
from emdamper.vehicle.full_car import FullCar, full_car
from emdamper.vehicle.full_ride import build_full_ride
from emdamper.vehicle.half_car import build_half_ride, half_car
from emdamper.vehicle.handling import braking, combined, steady_cornering
from emdamper.vehicle.metrics import ride_metrics
from emdamper.vehicle.modal import modal_skyhook
from emdamper.vehicle.quarter_car import QuarterCar, build_ride
from emdamper.vehicle.road import _roughness, random_tracks, track_coherence, velocity_psd
from emdamper.vehicle.simulation import simulate_ride
from emdamper.vehicle.transmissibility import input_responses

CAR = full_car("passenger-full")
SKY = Law("skyhook", 1500.0)


def _corner(metrics, quantity, suffix):
    if suffix == "":
        return getattr(metrics, quantity + "_rms")
    return metrics.other_rms[quantity + suffix]


def test_the_warp_is_the_roads_own_mode_and_no_pole_of_the_car():
    model = build_full_ride(CAR, EHA.parameters, SKY)
    # l A = 0: the road alone drives the warp, at -c per wheel's road speed.
    assert np.max(np.abs(model.warp @ model.A)) < 1e-12 * np.max(np.abs(model.A))
    c = np.array([1 / CAR.track_f, -1 / CAR.track_f, -1 / CAR.track_r, 1 / CAR.track_r])
    assert_allclose(model.warp @ model.B, -c, rtol=1e-14)
    # The loop's poles are A's but for the warp's zero.
    everything = np.sort_complex(np.linalg.eigvals(model.A))
    car = np.sort_complex(model.poles())
    assert car.size == everything.size - 1
    zero = np.argmin(np.abs(everything))
    assert abs(everything[zero]) < 1e-9
    assert_allclose(car, np.delete(everything, zero), rtol=1e-8, atol=1e-9)
    assert model.stable() and model.unstable_modes() == []


@pytest.mark.parametrize("element", [None, "eha"])
def test_a_symmetric_car_on_identical_tracks_has_the_half_cars_metrics(element):
    device = EHA.parameters if element else None
    law = SKY if element else None
    full = ride_metrics(build_full_ride(CAR, device, law), "C", 20.0)
    half = ride_metrics(build_half_ride(half_car("passenger-half"), device, device, law), "C", 20.0)
    assert full.method == "lyapunov"
    for name in (
        "body_acceleration_rms",
        "weighted_body_acceleration_rms",
        "suspension_deflection_rms",
        "dynamic_tyre_load_rms",
        "dynamic_load_ratio",
        "absorber_force_rms",
    ):
        assert getattr(full, name) == pytest.approx(getattr(half, name), rel=1e-9), name
    # Two sides: every power twice the half car's.
    for name in ("mean_power_dissipated", "mean_power_road", "mean_power_harvestable"):
        assert getattr(full, name) == pytest.approx(2 * getattr(half, name), rel=1e-9), name
    for suffix, theirs in (("_front_right", "suspension_deflection_rms"),):
        assert _corner(full, "suspension_deflection", suffix) == pytest.approx(
            getattr(half, theirs), rel=1e-9
        )
    assert full.other_rms["suspension_deflection_rear_right"] == pytest.approx(
        half.other_rms["suspension_deflection_rear"], rel=1e-9
    )
    assert full.other_rms["pitch_acceleration"] == pytest.approx(
        half.other_rms["pitch_acceleration"], rel=1e-9
    )
    # No roll (the projection's round-off aside).
    assert full.other_rms["roll_acceleration"] < 1e-7 * full.other_rms["pitch_acceleration"]


@pytest.mark.parametrize("method", ["lyapunov", "spectral"])
def test_the_anti_roll_bars_change_nothing_on_identical_tracks(method):
    bare = dataclasses.replace(CAR, k_arb_f=0.0, k_arb_r=0.0)
    with_bars = ride_metrics(build_full_ride(CAR, EHA.parameters, SKY), "C", 20.0, method=method)
    without = ride_metrics(build_full_ride(bare, EHA.parameters, SKY), "C", 20.0, method=method)
    load = with_bars.dynamic_tyre_load_rms
    for name, value in with_bars.other_rms.items():
        if "roll" in name or "lateral" in name:
            # No roll, no lateral transfer: round-off of the projection.
            assert value < 1e-6 * (load if "lateral" in name else 1.0), name
        else:
            assert value == pytest.approx(without.other_rms[name], rel=1e-8), name
    assert with_bars.body_acceleration_rms == pytest.approx(without.body_acceleration_rms, rel=1e-9)
    # ... and they do on tracks that differ.
    rolled = ride_metrics(
        build_full_ride(CAR, EHA.parameters, SKY), "C", 20.0, coherence="independent"
    )
    free = ride_metrics(
        build_full_ride(bare, EHA.parameters, SKY), "C", 20.0, coherence="independent"
    )
    assert (
        abs(free.other_rms["roll_acceleration"] / rolled.other_rms["roll_acceleration"] - 1) > 0.05
    )


def test_under_a_body_that_does_not_move_each_corner_is_a_quarter_car_on_any_tracks():
    # A body of 1e11 kg and inertias to match, no bars: the corners decouple,
    # each a quarter car with that body, whether the tracks are identical,
    # independent or partly coherent, and whatever the delay (the body's
    # coupling falls as 1 / m_s: 2.6e-4 at 1e7 kg, 2.6e-8 here).
    heavy = dataclasses.replace(CAR, m_s=1e11, I_x=1e11, I_y=1e11, k_arb_f=0.0, k_arb_r=0.0)
    model = build_full_ride(heavy, EHA.parameters)
    for m_u, k_s, c_s, k_t, suffixes in (
        (45.0, 28e3, 1800.0, 200e3, ("", "_front_right")),
        (40.0, 24e3, 1600.0, 200e3, ("_rear_left", "_rear_right")),
    ):
        quarter = QuarterCar(m_s=1e11, m_u=m_u, k_s=k_s, c_s=c_s, k_t=k_t)
        reference = ride_metrics(build_ride(quarter, EHA.parameters), "C", 20.0, method="spectral")
        for coherence in ("identical", "independent", "isotropic"):
            got = ride_metrics(model, "C", 20.0, method="spectral", coherence=coherence)
            for suffix in suffixes:
                for quantity in ("dynamic_tyre_load", "suspension_deflection", "absorber_force"):
                    assert _corner(got, quantity, suffix) == pytest.approx(
                        getattr(reference, quantity + "_rms"), rel=1e-6
                    ), (coherence, suffix, quantity)


def test_independent_tracks_are_the_identical_and_the_antisymmetric_roads_halved():
    # For a left-right symmetric car, h_L + h_R is the response to identical
    # tracks and h_L - h_R to opposite ones: |h_L|^2 + |h_R|^2 is half the
    # sum of their squares, so the mean squares of independent tracks are
    # the mean of those two roads'.
    model = build_full_ride(CAR, EHA.parameters, SKY)
    independent = ride_metrics(model, "C", 20.0, method="spectral", coherence="independent")
    identical = ride_metrics(model, "C", 20.0, method="spectral")
    opposite = dataclasses.replace(model, B=model.B * np.array([1.0, -1.0, 1.0, -1.0]))
    opposite = dataclasses.replace(
        opposite,
        outputs={
            k: (C, D * np.array([1.0, -1.0, 1.0, -1.0])) for k, (C, D) in model.outputs.items()
        },
        tracks=(),
    )
    # (the opposite road as one track's: its warp moves, so it takes the grid)
    antisymmetric = ride_metrics(opposite, "C", 20.0, method="spectral")
    for name in ("roll_acceleration", "pitch_acceleration", "dynamic_tyre_load_rear_right"):
        expected = (identical.other_rms[name] ** 2 + antisymmetric.other_rms[name] ** 2) / 2
        assert independent.other_rms[name] ** 2 == pytest.approx(expected, rel=1e-9), name
    assert antisymmetric.body_acceleration_rms < 1e-9 * identical.body_acceleration_rms


@pytest.mark.parametrize("coherence", ["independent", "isotropic"])
def test_the_spectral_route_is_the_cross_spectral_matrix_of_the_four_wheels(coherence):
    # h S h^H with S_ij = G gamma_ij e^{-j omega (tau_i - tau_j)}, on a grid
    # a hundred times finer, by Simpson's rule: the route's grid holds 1e-6.
    model = build_full_ride(CAR, EHA.parameters, SKY)
    speed = 20.0
    got = ride_metrics(model, "C", speed, coherence=coherence)
    band = (0.011 * speed, 2.83 * speed)
    f = np.logspace(math.log10(band[0]), math.log10(band[1]), 48001)
    per_input, delay = input_responses(model, f, speed)
    gamma = track_coherence(f / speed, CAR.track_f, coherence)
    tracks = np.array(model.tracks)
    same = tracks[:, None] == tracks[None, :]
    S = np.where(same[None], 1.0, gamma[:, None, None]) * (
        delay[:, :, None] * np.conj(delay[:, None, :])
    )
    G = velocity_psd(f, speed, _roughness("C"))
    for name in ("body_acceleration", "roll_acceleration", "suspension_deflection_rear_right"):
        C, D = model.outputs[name]
        h = np.einsum("n,fnk->fk", C, per_input) + D  # per input, no delay
        psd = np.real(np.einsum("fi,fij,fj->f", h, S, np.conj(h))) * G
        expected = math.sqrt(simpson(psd * f, x=np.log(f)))
        value = got.body_acceleration_rms if name == "body_acceleration" else got.other_rms[name]
        assert value == pytest.approx(expected, rel=1e-6), name


def test_a_time_run_on_coherent_tracks_meets_the_stationary_metrics():
    # 400 s of isotropic tracks (random phases), the rear wheels delayed:
    # the RMS values against the spectral route on the same band. The
    # realisation's cross-spectrum is the model's only on average over its
    # bins: over seeds 0 to 7 the largest error of these five values was
    # 2.3 %, so 3 % both ways (and identical tracks would not roll at all).
    speed, dt, duration = 20.0, 2e-3, 400.0
    model = build_full_ride(CAR, EHA.parameters, SKY)
    expected = ride_metrics(model, "C", speed, method="spectral", coherence="isotropic")
    wrong = ride_metrics(model, "C", speed, method="spectral", coherence="identical")
    left, right = random_tracks("C", speed, duration, dt, CAR.track_f, "isotropic", seed=3)
    run = simulate_ride(model, left, speed=speed, right=right).rms(settle=20.0)
    names = (
        "roll_acceleration",
        "roll_angle",
        "dynamic_tyre_load_rear_right",
        "pitch_acceleration",
    )
    for name in names:
        assert run[name] == pytest.approx(expected.other_rms[name], rel=0.03), name
    assert run["body_acceleration"] == pytest.approx(expected.body_acceleration_rms, rel=0.03)
    assert abs(run["roll_acceleration"] / wrong.other_rms["roll_acceleration"]) > 1e3


def _roll_stiffness(car):
    # Each axle's springs and bar, k_s t^2/2 + k_arb, in series with its
    # tyres, k_t t^2/2 [N m/rad].
    axles = []
    for k_s, k_arb, k_t, t in (
        (car.k_sf, car.k_arb_f, car.k_tf, car.track_f),
        (car.k_sr, car.k_arb_r, car.k_tr, car.track_r),
    ):
        springs, tyres = k_s * t**2 / 2 + k_arb, k_t * t**2 / 2
        axles.append(springs * tyres / (springs + tyres))
    return axles


@pytest.mark.parametrize("element", [None, "eha"])
def test_a_steady_turn_rolls_the_body_and_moves_the_load_as_the_closed_forms_say(element):
    # Roll angle m_s a_y (h_cg - h_ra) / K; each axle's lateral transfer
    # K_axle phi / t plus its share of the body at its roll centre,
    # m_s (l / L) a_y h_r / t (Gillespie's steady-state formula).
    a_y = 0.5 * 9.81
    manoeuvre = steady_cornering(a_y, 8.0, 1e-3, ramp=0.5)
    road = Record(time=manoeuvre.time, velocity=np.zeros_like(manoeuvre.time))
    device = EHA.parameters if element else None
    model = build_full_ride(CAR, device, SKY if element else None)
    run = simulate_ride(model, road, speed=20.0, manoeuvre=manoeuvre)
    K_f, K_r = _roll_stiffness(CAR)
    # The roll axis under the centre of gravity: a / L of the way from the
    # front roll centre to the rear one.
    h_ra = CAR.h_rf + (CAR.h_rr - CAR.h_rf) * CAR.a / CAR.wheelbase
    phi = CAR.m_s * a_y * (CAR.h_cg - h_ra) / (K_f + K_r)
    assert run.signals["roll_angle"][-1] == pytest.approx(phi, rel=1e-5)
    front = K_f * phi / CAR.track_f + CAR.m_s * CAR.b / CAR.wheelbase * a_y * CAR.h_rf / CAR.track_f
    rear = K_r * phi / CAR.track_r + CAR.m_s * CAR.a / CAR.wheelbase * a_y * CAR.h_rr / CAR.track_r
    assert run.signals["lateral_load_transfer_front"][-1] == pytest.approx(front, rel=1e-5)
    assert run.signals["lateral_load_transfer_rear"][-1] == pytest.approx(rear, rel=1e-5)
    # The outer (right) tyres take it, the inner ones give it up.
    assert run.signals["dynamic_tyre_load_front_right"][-1] == pytest.approx(front, rel=1e-5)
    assert run.signals["dynamic_tyre_load"][-1] == pytest.approx(-front, rel=1e-5)
    assert abs(run.signals["pitch_angle"][-1]) < 1e-9


def test_braking_moves_the_body_share_of_the_load_to_the_front_axle():
    # Statics: m_s a_x h_cg / (a + b) from the rear tyres to the front, and
    # the body pitches nose down.
    a_x = 0.8 * 9.81
    manoeuvre = braking(a_x, 8.0, 1e-3, hold=20.0)
    road = Record(time=manoeuvre.time, velocity=np.zeros_like(manoeuvre.time))
    pitched = dataclasses.replace(CAR, h_pc=0.1)
    run = simulate_ride(build_full_ride(pitched, None), road, speed=20.0, manoeuvre=manoeuvre)
    transfer = CAR.m_s * a_x * CAR.h_cg / CAR.wheelbase
    assert run.signals["longitudinal_load_transfer"][-1] == pytest.approx(transfer, rel=1e-6)
    assert run.signals["pitch_angle"][-1] < 0
    assert abs(run.signals["roll_angle"][-1]) < 1e-12


def test_a_pothole_under_the_left_wheels_reaches_the_rear_one_later():
    from emdamper.vehicle.road import pothole

    speed, dt = 15.0, 1e-3
    hole = pothole(0.03, 0.5, speed, 1.5, dt, start=0.2)
    flat = Record(time=hole.time, velocity=np.zeros_like(hole.time))
    run = simulate_ride(build_full_ride(CAR, EHA.parameters, SKY), hole, speed=speed, right=flat)
    t = run.time
    # When each left tyre's deflection first reaches a third of its peak.
    front_left, rear_left = (
        np.abs(run.signals[name]) for name in ("tyre_deflection", "tyre_deflection_rear_left")
    )
    start = t[np.argmax(front_left > front_left.max() / 3)]
    rear = t[np.argmax(rear_left > rear_left.max() / 3)]
    assert rear - start == pytest.approx(CAR.wheelbase / speed, abs=3 * dt)
    # The right wheels only feel it through the body and the bars.
    left = np.max(np.abs(run.signals["tyre_deflection"]))
    assert np.max(np.abs(run.signals["tyre_deflection_front_right"])) < 0.2 * left


def test_bad_tracks_and_manoeuvres_are_refused_with_what_is_allowed():
    model = build_full_ride(CAR, None)
    half = build_half_ride(half_car("passenger-half"), None, None)
    with pytest.raises(InputError, match="coherence = 'sideways' is not allowed"):
        ride_metrics(model, "C", 20.0, coherence="sideways")
    with pytest.raises(InputError, match="needs a car on two tracks"):
        ride_metrics(half, "C", 20.0, coherence="independent")
    with pytest.raises(InputError, match="two tracks that differ take the spectral route"):
        ride_metrics(model, "C", 20.0, method="lyapunov", coherence="isotropic")
    manoeuvre = steady_cornering(3.0, 1.0, 1e-3)
    road = Record(time=manoeuvre.time, velocity=np.zeros_like(manoeuvre.time))
    with pytest.raises(InputError, match="a manoeuvre needs a full car"):
        simulate_ride(half, road, speed=20.0, manoeuvre=manoeuvre)
    with pytest.raises(InputError, match="give the speed"):
        simulate_ride(model, road)
    short = Record(time=road.time[:10], velocity=road.velocity[:10])
    with pytest.raises(InputError, match="sample them alike"):
        simulate_ride(model, short, speed=20.0, manoeuvre=manoeuvre)
    with pytest.raises(InputError, match="overrides: unknown corner 'middle'"):
        FullCar(**{**CAR.__dict__, "overrides": {"middle": {"k_s": 1.0}}})
    with pytest.raises(InputError, match=r"overrides.front_left.k_s"):
        FullCar(**{**CAR.__dict__, "overrides": {"front_left": {"k_s": -1.0}}})


def test_a_corner_override_changes_that_corner_alone():
    soft = FullCar(**{**CAR.__dict__, "overrides": {"rear_right": {"k_s": 20e3, "m_u": 42.0}}})
    assert soft.axle("k_s") == (28e3, 28e3, 24e3, 20e3)
    assert soft.axle("m_u") == (45.0, 45.0, 40.0, 42.0)
    assert soft.static_loads[3] - CAR.static_loads[3] == pytest.approx(2.0 * 9.80665, rel=1e-12)
    # An asymmetric car rolls on identical tracks.
    metrics = ride_metrics(build_full_ride(soft, None), "C", 20.0)
    assert metrics.other_rms["roll_acceleration"] > 1e-3


def test_a_modal_skyhook_damps_heave_pitch_and_roll_each_with_its_own_gain():
    # Ideal actuators: the body's own rows gain exactly -c_h / m_s,
    # -c_p / I_y and -c_r / I_x, and nothing couples the three.
    gains = (2500.0, 1800.0, 900.0)
    plain = build_full_ride(CAR, "ideal")
    modal = build_full_ride(CAR, "ideal", modal_skyhook(CAR, "ideal", *gains))
    body = (4, 5, 6)  # heave speed, pitch rate, roll rate
    change = (modal.A - plain.A)[np.ix_(body, body)]
    assert_allclose(change, -np.diag(np.array(gains) / [CAR.m_s, CAR.I_y, CAR.I_x]), atol=1e-12)
    # The wheels take the reaction: each the negative of its corner's force.
    wheels = (11, 12, 13, 14)
    forces = (
        np.array(modal.outputs["actuator_force"][0]),
        np.array(modal.outputs["actuator_force_rear_right"][0]),
    )
    m_u = CAR.axle("m_u")
    assert_allclose((modal.A - plain.A)[wheels[0]], -forces[0] / m_u[0], atol=1e-12)
    assert_allclose((modal.A - plain.A)[wheels[3]], -forces[1] / m_u[3], atol=1e-12)
    # Pure roll damping leaves heave and pitch alone on identical tracks.
    rolled = ride_metrics(
        build_full_ride(CAR, "ideal", modal_skyhook(CAR, "ideal", roll=5e3)), "C", 20.0
    )
    free = ride_metrics(plain, "C", 20.0)
    assert rolled.body_acceleration_rms == pytest.approx(free.body_acceleration_rms, rel=1e-9)
    # ... and with absorbers (their states in the rows), the loop is stable.
    absorbed = build_full_ride(CAR, EHA.parameters, modal_skyhook(CAR, EHA.parameters, *gains))
    assert absorbed.stable()
    with pytest.raises(InputError, match=r"roll = -1\.0 N m s/rad"):
        modal_skyhook(CAR, "ideal", roll=-1.0)
    with pytest.raises(InputError, match="a force element at every corner"):
        modal_skyhook(CAR, [EHA, EHA, None, EHA], heave=1.0)


def test_a_seat_feels_the_body_at_its_place_weighted_as_iso_2631_says():
    # Its vertical acceleration is the body's three combined (the same
    # transfer function); its weighted RMS on either route is the Lyapunov
    # route's of that output through Wk (and Wd for the lateral one), so
    # the spectral grid agrees with it on a road of the whole band.
    seat = (0.3, 0.4, 0.9)
    model = build_full_ride(CAR, EHA.parameters, SKY, seat=seat)
    plain = build_full_ride(CAR, EHA.parameters, SKY)
    f = np.array([0.7, 1.5, 4.0, 9.0])
    from emdamper.vehicle.transmissibility import response

    vertical = response(model, "seat_vertical_acceleration", f, 20.0)
    expected = sum(
        w * response(plain, name, f, 20.0)
        for name, w in (
            ("body_acceleration", 1.0),
            ("pitch_acceleration", 0.3),
            ("roll_acceleration", 0.4),
        )
    )
    assert_allclose(vertical, expected, rtol=1e-12)
    h_ra = CAR.h_rf + (CAR.h_rr - CAR.h_rf) * CAR.a / CAR.wheelbase
    # (on identical tracks the car does not roll: the rows themselves)
    seat_rows, roll_rows = (
        model.outputs["seat_lateral_acceleration"],
        plain.outputs["roll_acceleration"],
    )
    pairs = zip(seat_rows, roll_rows, strict=True)
    for got, roll in pairs:
        assert_allclose(got, -(0.9 - h_ra) * roll, rtol=1e-12, atol=1e-12)
    # Weighted: the Lyapunov route on independent tracks is not available,
    # so identical tracks (heave and pitch) for Wk, an asymmetric car for Wd.
    metrics = ride_metrics(model, "C", 20.0)
    on_grid = ride_metrics(model, "C", 20.0, method="spectral", n_band=(1e-4, 50.0))
    for name in ("weighted_seat_vertical_acceleration", "seat_vertical_acceleration"):
        assert on_grid.other_rms[name] == pytest.approx(metrics.other_rms[name], rel=2e-3), name
    assert (
        metrics.other_rms["weighted_seat_vertical_acceleration"]
        < metrics.other_rms["seat_vertical_acceleration"]
    )
    rolled = ride_metrics(model, "C", 20.0, coherence="isotropic")
    # Wd passes little above 2 Hz, Wk much: the lateral's weighting cuts more.
    ratio_lateral = (
        rolled.other_rms["weighted_seat_lateral_acceleration"]
        / rolled.other_rms["seat_lateral_acceleration"]
    )
    ratio_vertical = (
        rolled.other_rms["weighted_seat_vertical_acceleration"]
        / rolled.other_rms["seat_vertical_acceleration"]
    )
    assert ratio_lateral < ratio_vertical
    # In a steady turn the seat feels the turn less its roll's share (none, once steady).
    manoeuvre = steady_cornering(3.0, 6.0, 1e-3)
    road = Record(time=manoeuvre.time, velocity=np.zeros_like(manoeuvre.time))
    run = simulate_ride(model, road, speed=20.0, manoeuvre=manoeuvre)
    assert run.signals["seat_lateral_acceleration"][-1] == pytest.approx(3.0, rel=1e-6)


def test_a_limited_run_keeps_every_corners_machine_within_its_force_limit():
    # The same braked turn on a rough road with and without a 250 N limit:
    # unlimited, the machines exceed it; limited, none does, and the
    # corners' powers and the load transfer are still reported.
    from emdamper.simulation.engine import Limits

    turn = combined(steady_cornering(4.0, 3.0, 1e-3), braking(3.0, 3.0, 1e-3, start=1.5))
    left, right = random_tracks("D", 20.0, 3.0, 1e-3, CAR.track_f, "isotropic", seed=2)
    model = build_full_ride(CAR, EHA.parameters, SKY)
    free = simulate_ride(model, left, speed=20.0, right=right, manoeuvre=turn)
    limited = simulate_ride(
        model, left, speed=20.0, right=right, manoeuvre=turn, limits=Limits(force=250.0)
    )
    for suffix in ("", "_front_right", "_rear_left", "_rear_right"):
        name = "actuator_force" + suffix
        assert np.max(np.abs(free.signals[name])) > 300.0, name
        assert np.max(np.abs(limited.signals[name])) <= 250.0 * (1 + 1e-9), name
    assert {"dissipated_front_left", "harvest"} <= set(limited.power)
    # Steady at the end: the limit changes the transient, not the statics.
    steady = free.signals["longitudinal_load_transfer"][-300:].mean()
    assert limited.signals["longitudinal_load_transfer"][-300:].mean() == pytest.approx(
        steady, rel=0.15
    )


@pytest.mark.parametrize("coherence", ["identical", "isotropic"])
def test_a_family_of_devices_is_a_batch_with_each_designs_metrics(coherence):
    # Three EHA variants (m_eq) at every corner: the batch's metrics are,
    # design by design, those of the full car built with that device alone.
    from emdamper import Parameters

    family = Parameters(
        m_eq=np.array([5.0, 20.0, 60.0]),
        c_eq=EHA.parameters.c_eq,
        c_1=EHA.parameters.c_1,
        c_m=EHA.parameters.c_m,
        k_m=EHA.parameters.k_m,
    )
    batch = build_full_ride(CAR, family, SKY)
    assert batch.A.shape[:-2] == (3,)
    metrics = ride_metrics(batch, "C", 20.0, coherence=coherence)
    assert metrics.stable.shape == (3,) and metrics.stable.all()
    for i in range(3):
        alone = ride_metrics(build_full_ride(CAR, family[i], SKY), "C", 20.0, coherence=coherence)
        assert metrics.body_acceleration_rms[i] == pytest.approx(
            alone.body_acceleration_rms, rel=1e-12
        )
        # (no roll on identical tracks but the projection's round-off)
        assert metrics.other_rms["roll_acceleration"][i] == pytest.approx(
            alone.other_rms["roll_acceleration"], rel=1e-9, abs=1e-6
        )
        assert metrics.other_means["mean_power_harvestable_rear_left"][i] == pytest.approx(
            alone.other_means["mean_power_harvestable_rear_left"], rel=1e-12
        )
    # The inertance changes the ride: the designs differ.
    assert np.ptp(metrics.absorber_force_rms) > 0.01 * metrics.absorber_force_rms.mean()
    with pytest.raises(InputError, match="do not broadcast together"):
        build_full_ride(CAR, [family, family[:2], family, family])


@pytest.mark.parametrize("coherence", ["identical", "isotropic"])
def test_a_family_of_cars_and_devices_broadcasts_into_a_batch_of_each_design(coherence):
    # Front springs, wheels and tracks (3, 1) against inertances (2,): six
    # designs, each the car and the device of its place (its static loads
    # and its tracks' coherence its own).
    from emdamper import Parameters

    cars = FullCar(
        **{
            **CAR.__dict__,
            "k_sf": np.array([[22e3], [28e3], [34e3]]),
            "track_f": np.array([[1.5], [1.55], [1.6]]),
            "m_uf": np.array([[35.0], [45.0], [55.0]]),
            # (not symmetric: it rolls on identical tracks too)
            "overrides": {"rear_right": {"k_s": 20e3}},
        }
    )
    devices = Parameters(
        m_eq=np.array([5.0, 40.0]),
        c_eq=EHA.parameters.c_eq,
        c_1=EHA.parameters.c_1,
        c_m=EHA.parameters.c_m,
        k_m=EHA.parameters.k_m,
    )
    batch = build_full_ride(cars, devices, SKY)
    assert batch.A.shape[:-2] == (3, 2)
    metrics = ride_metrics(batch, "C", 20.0, coherence=coherence)
    for i in range(3):
        for j in range(2):
            alone = ride_metrics(
                build_full_ride(cars[i, 0], devices[j], SKY), "C", 20.0, coherence=coherence
            )
            assert metrics.dynamic_load_ratio[i, j] == pytest.approx(
                alone.dynamic_load_ratio, rel=1e-12
            )
            assert metrics.other_rms["pitch_acceleration"][i, j] == pytest.approx(
                alone.other_rms["pitch_acceleration"], rel=1e-12
            )
            assert metrics.other_rms["roll_acceleration"][i, j] == pytest.approx(
                alone.other_rms["roll_acceleration"], rel=1e-9, abs=1e-6
            )
    # The softer front spring lets the front deflect more, whatever the device.
    assert np.all(np.diff(metrics.suspension_deflection_rms, axis=0) < 0)


def test_rear_records_take_the_place_of_the_speeds_delay():
    # At 20 m/s the wheelbase's 0.135 s is 135 steps of 1 ms: the speed's
    # delay is then each track shifted by 135 samples (zero before the
    # record), and rear records shifted so give the same run. (Records built
    # by random_tracks with its exact delay serve where a delay falls
    # between samples.)
    model = build_full_ride(CAR, EHA.parameters, SKY)
    left, right = random_tracks("C", 20.0, 3.0, 1e-3, CAR.track_f, "isotropic", seed=5)

    def shifted(record):
        v = np.concatenate([np.zeros(135), record.velocity[:-135]])
        return Record(time=record.time, velocity=v)

    by_speed = simulate_ride(model, left, speed=20.0, right=right)
    by_records = simulate_ride(model, left, right=right, rear=(shifted(left), shifted(right)))
    for signal in ("suspension_deflection_rear_right", "roll_acceleration", "body_acceleration"):
        assert_allclose(by_records.signals[signal], by_speed.signals[signal], rtol=1e-9, atol=1e-12)
    # Swapping the rear pair is seen: the records are used as given.
    swapped = simulate_ride(model, left, right=right, rear=(shifted(right), shifted(left)))
    assert not np.allclose(
        swapped.signals["roll_acceleration"], by_speed.signals["roll_acceleration"]
    )
    with pytest.raises(InputError, match="not both"):
        simulate_ride(model, left, speed=20.0, rear=(left, right))


def test_a_limited_run_gives_each_corners_take_and_they_add_up():
    from emdamper.simulation.engine import Limits

    left, right = random_tracks("C", 20.0, 2.0, 1e-3, CAR.track_f, "isotropic", seed=4)
    model = build_full_ride(CAR, EHA.parameters, SKY)
    run = simulate_ride(model, left, speed=20.0, right=right, limits=Limits(force=200.0))
    corners = [
        run.power[f"harvest_{place}"]
        for place in ("front_left", "front_right", "rear_left", "rear_right")
    ]
    assert_allclose(sum(corners), run.power["harvest"], rtol=1e-12, atol=1e-12)
    # With a limit never reached, each corner's take is the model's own
    # power form of an unlimited run (the nonlinear engine holds each step's
    # force, the linear one its exact update: 2e-4 of the peak apart).
    loose = simulate_ride(model, left, speed=20.0, right=right, limits=Limits(force=1e9))
    free = simulate_ride(model, left, speed=20.0, right=right)
    scale = np.max(np.abs(free.power["harvestable_rear_left"]))
    assert_allclose(
        loose.power["harvest_rear_left"], free.power["harvestable_rear_left"], atol=1e-3 * scale
    )
