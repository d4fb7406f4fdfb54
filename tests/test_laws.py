"""Every control law and vehicle quantity against a reference worked out independently.

The references are the two-mass quarter car's equations solved by hand at
each frequency (the law's force written out term by term), statics, and the
ISO 2631-1 table; none of them goes through emdamper's assembly of the loop.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import EHA, ROT
from emdamper.vehicle import (
    COMFORT_BANDS,
    GRAVITY,
    HalfCar,
    Law,
    QuarterCar,
    build_half_ride,
    build_ride,
    comfort_band,
    ride_metrics,
    transmissibility,
)

CAR = QuarterCar(m_s=320.0, m_u=45.0, k_s=18e3, k_t=210e3, c_s=400.0, c_tyre=150.0)
F = np.logspace(-1, 2, 40)


def hand_solution(car, law, f):
    """Body and wheel displacement per unit road displacement, by hand.

    Body:  m_s s^2 Zs = -k_s (Zs - Zu) - c_s s (Zs - Zu) + F_law
    Wheel: m_u s^2 Zu = +k_s (Zs - Zu) + c_s s (Zs - Zu) - F_law
                        - k_t (Zu - 1) - c_tyre s (Zu - 1)
    with the law's force on the body, F_law = -c_a (b s Zs - w s Zu):
    viscous (b, w) = (1, 1), skyhook (1, 0), groundhook (0, 1), hybrid
    (alpha, 1 - alpha); each read off the law's physical definition
    (skyhook: a damper from the body to the sky; groundhook: from the wheel
    to the ground, acting on the wheel).
    """
    c = law.gain
    b, w = {
        "viscous": (1.0, 1.0),
        "skyhook": (1.0, 0.0),
        "groundhook": (0.0, 1.0),
        "hybrid": (law.alpha, 1.0 - law.alpha),
    }[law.kind]
    out = []
    for s in 2j * np.pi * np.asarray(f):
        suspension = car.k_s + car.c_s * s
        tyre = car.k_t + car.c_tyre * s
        M = np.array(
            [
                [car.m_s * s**2 + suspension + c * b * s, -suspension - c * w * s],
                [-suspension - c * b * s, car.m_u * s**2 + suspension + tyre + c * w * s],
            ]
        )
        out.append(np.linalg.solve(M, np.array([0.0, tyre])))
    Z = np.array(out)
    return Z[:, 0], Z[:, 1]


LAWS = [
    Law("viscous", 1800.0),
    Law("skyhook", 2500.0),
    Law("groundhook", 2500.0),
    Law("hybrid", 2500.0, alpha=0.3),
]


@pytest.mark.parametrize("law", LAWS, ids=[law.kind for law in LAWS])
def test_each_law_through_an_ideal_actuator_is_its_hand_solved_quarter_car(law):
    zs, zu = hand_solution(CAR, law, F)
    s = 2j * np.pi * F
    model = build_ride(CAR, "ideal", law)
    expected = {
        "body_acceleration": s**2 * zs,
        "suspension_deflection": zs - zu,
        "tyre_deflection": zu - 1.0,
        # More load on the road is positive: the tyre pushes down on it.
        "dynamic_tyre_load": -(CAR.k_t + CAR.c_tyre * s) * (zu - 1.0),
    }
    for quantity, value in expected.items():
        assert_allclose(transmissibility(model, quantity, F), value, rtol=1e-9, err_msg=quantity)
    # The actuator's force is the law's, as defined above.
    c, b, w = (
        law.gain,
        *{"viscous": (1, 1), "skyhook": (1, 0), "groundhook": (0, 1)}.get(
            law.kind, (law.alpha, 1 - law.alpha)
        ),
    )
    assert_allclose(
        transmissibility(model, "actuator_force", F), -c * (b * s * zs - w * s * zu), rtol=1e-9
    )


def test_hybrid_at_its_ends_is_skyhook_and_groundhook():
    for alpha, pure in ((1.0, "skyhook"), (0.0, "groundhook")):
        hybrid = build_ride(CAR, ROT.parameters, Law("hybrid", 2000.0, alpha=alpha))
        reference = build_ride(CAR, ROT.parameters, Law(pure, 2000.0))
        assert_allclose(hybrid.A, reference.A, rtol=0, atol=0)


def test_skyhook_with_an_infinitely_heavy_body_is_a_damper_to_the_sky_on_the_wheel():
    # A body too heavy to move: the wheel sits between the road and a rigid
    # body, skyhook then acts on nothing (v_s = 0), groundhook as a damper
    # c_a from the wheel to the ground.
    heavy = QuarterCar(m_s=1e12, m_u=45.0, k_s=18e3, k_t=210e3)
    s = 2j * np.pi * F
    wheel = (heavy.k_t) / (heavy.m_u * s**2 + heavy.k_s + heavy.k_t)
    sky = build_ride(heavy, "ideal", Law("skyhook", 3000.0))
    assert_allclose(transmissibility(sky, "tyre_deflection", F), wheel - 1.0, rtol=1e-6)
    ground = (heavy.k_t) / (heavy.m_u * s**2 + 3000.0 * s + heavy.k_s + heavy.k_t)
    hook = build_ride(heavy, "ideal", Law("groundhook", 3000.0))
    assert_allclose(transmissibility(hook, "tyre_deflection", F), ground - 1.0, rtol=1e-6)


def test_the_dynamic_tyre_load_follows_the_road_at_high_frequency():
    # Far above wheel hop the wheel stands still: pushing the road up by z_r
    # compresses the tyre, so the load on the road grows by k_t z_r, in phase;
    # the wheel's residual motion is of order (k_s + k_t) / (m_u omega^2).
    car = QuarterCar(m_s=320.0, m_u=45.0, k_s=18e3, k_t=210e3, c_s=400.0)
    omega = 2 * math.pi * 2e3
    load = transmissibility(build_ride(car, None), "dynamic_tyre_load", [2e3])[0]
    residual = (car.k_s + car.k_t) / (car.m_u * omega**2)
    assert load.real > 0
    assert abs(load / car.k_t - 1) < 2 * residual


def test_the_static_tyre_load_carries_both_masses():
    assert CAR.static_tyre_load == pytest.approx((320.0 + 45.0) * 9.80665, rel=1e-15)
    metrics = ride_metrics(build_ride(CAR, None), "C", 20.0)
    assert metrics.dynamic_load_ratio == pytest.approx(
        metrics.dynamic_tyre_load_rms / ((320.0 + 45.0) * 9.80665), rel=1e-12
    )


CAR2 = HalfCar(
    m_s=1200.0, I_y=1700.0, a=1.0, b=1.6, m_uf=45.0, m_ur=38.0,
    k_sf=28e3, k_sr=24e3, k_tf=2e5, k_tr=1.9e5, c_sf=1800.0, c_sr=1500.0,
)  # fmt: skip


def test_the_half_car_s_axle_loads_are_those_of_statics():
    # Moments about the rear axle: the front carries m_s g b / (a + b), the
    # rear m_s g a / (a + b), each with its own wheel.
    front, rear = CAR2.static_loads
    assert front == pytest.approx(1200.0 * GRAVITY * 1.6 / 2.6 + 45.0 * GRAVITY, rel=1e-15)
    assert rear == pytest.approx(1200.0 * GRAVITY * 1.0 / 2.6 + 38.0 * GRAVITY, rel=1e-15)
    assert front > rear  # the centre of mass is nearer the front axle (a < b)


def test_each_axle_s_dynamic_load_ratio_is_over_its_own_static_load():
    metrics = ride_metrics(build_half_ride(CAR2, ROT.parameters, EHA.parameters), "C", 20.0)
    front, rear = CAR2.static_loads
    assert metrics.dynamic_load_ratio == pytest.approx(metrics.dynamic_tyre_load_rms / front)
    rear_rms = metrics.other_rms["dynamic_tyre_load_rear"]
    assert metrics.other_rms["dynamic_load_ratio_rear"] == pytest.approx(rear_rms / rear)


# ISO 2631-1:1997, Annex C.2.3: likely reactions to weighted RMS accelerations.
ISO_2631 = [
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
]


def test_the_comfort_bands_are_the_standard_s():
    assert list(COMFORT_BANDS) == ISO_2631


@pytest.mark.parametrize("edge", [0.315, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5])
def test_each_comfort_threshold_switches_the_reactions_exactly_there(edge):
    below, above = comfort_band(edge * (1 - 1e-9)), comfort_band(edge * (1 + 1e-9))

    def expected(value):
        return " / ".join(label for low, high, label in ISO_2631 if low <= value < high)

    assert below == expected(edge * (1 - 1e-9))
    assert above == expected(edge * (1 + 1e-9))
    assert below != above


def _machine():
    from emdamper.machine import Machine

    # k_e = k_t in SI: the machine converts without loss but for its copper.
    return Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60, bandwidth_hz=800.0)


SETTINGS = {
    "passive": (None, Law(), "ideal", None),
    "ideal actuator": ("ideal", Law("skyhook", 2000.0), "ideal", None),
    "absorber, ideal machine": (ROT.parameters, Law("skyhook", 2000.0), "ideal", None),
    "absorber, current loop": (EHA.parameters, Law("viscous", 1500.0), "current", None),
    "absorber, shunt": (EHA.parameters, Law(), "shunt", 1.5),
}


@pytest.mark.parametrize("setting", sorted(SETTINGS))
@pytest.mark.parametrize("method", ["lyapunov", "spectral"])
def test_the_power_balance_closes_for_every_machine_mode(setting, method):
    # A white road speed of two-sided intensity W puts k_t W / 2 into a
    # quarter car without tyre damping (E[k_t (z_r - z_u) w] with the tyre
    # deflection driven by -w): all of it must be dissipated or taken by the
    # machine, and what the machine takes goes to its copper and its load.
    element, law, mode, R_ext = SETTINGS[setting]
    machine = _machine() if mode != "ideal" else None
    car = QuarterCar(m_s=320.0, m_u=45.0, k_s=18e3, k_t=210e3, c_s=300.0)
    model = build_ride(car, element, law, machine, mode, R_ext)
    band = (1e-5, 1e3) if method == "spectral" else (0.011, 2.83)
    m = ride_metrics(model, "C", 20.0, method=method, n_band=band)
    W = 4 * math.pi**2 * 256e-6 * 0.1**2 * 20.0 / 2
    rtol = 1e-9 if method == "lyapunov" else 5e-3
    assert m.mean_power_road == pytest.approx(car.k_t * W / 2, rel=rtol)
    assert m.mean_power_dissipated + m.mean_power_machine == pytest.approx(
        m.mean_power_road, rel=rtol
    )
    assert m.mean_power_copper + m.mean_power_load == pytest.approx(m.mean_power_machine, rel=1e-9)
    if mode == "ideal":
        assert m.mean_power_copper == 0.0
    else:
        assert m.mean_power_copper > 0
    assert m.mean_power_harvestable == m.mean_power_load  # its deprecated name


def test_a_shunt_s_power_is_counted_once():
    # The power into R_ext is the load's, not also a dissipation.
    car = QuarterCar(m_s=320.0, m_u=45.0, k_s=18e3, k_t=210e3, c_s=300.0)
    model = build_ride(car, EHA.parameters, Law(), _machine(), "shunt", 1.5)
    m = ride_metrics(model, "C", 20.0)
    assert m.mean_power_load > 0
    assert m.mean_power_dissipated + m.mean_power_load < m.mean_power_road
    assert set(model.forms) == {
        "passive_damper", "dissipated_eq", "dissipated_leakage", "dissipated_compliance",
    }  # fmt: skip


def test_a_law_that_feeds_energy_in_draws_power():
    # The free-end law pushes energy into the suspension in the EHA's active
    # band: on a road the machine's take is then negative, and so is its
    # load (the ideal machine loses nothing): power drawn, not harvested.
    from emdamper.vehicle import quarter_car

    m = ride_metrics(
        build_ride(quarter_car("matlab"), EHA.parameters, Law("viscous", 1500.0)), "C", 20.0
    )
    assert m.mean_power_machine < 0
    assert m.mean_power_load == m.mean_power_machine
    assert m.mean_power_dissipated > m.mean_power_road  # the road and the machine both feed it
