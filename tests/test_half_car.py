import dataclasses
import math
from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import EHA, ROT, InputError
from emdamper.io.vehicles import vehicle_from_toml
from emdamper.vehicle import (
    HalfCar,
    Law,
    QuarterCar,
    build_half_ride,
    build_ride,
    half_car,
    ride_metrics,
    transmissibility,
)

V = 20.0
DECOUPLED = HalfCar(
    m_s=1200.0,
    I_y=1200.0 * 1.2 * 1.5,
    a=1.2,
    b=1.5,
    m_uf=45.0,
    m_ur=40.0,
    k_sf=28e3,
    k_sr=24e3,
    k_tf=2e5,
    k_tr=2e5,
    c_sf=1800.0,
    c_sr=1600.0,
)


def test_pitch_inertia_m_a_b_decouples_into_two_quarter_cars():
    # I_y = m_s a b: each axle is a quarter car with sprung mass m_s b/(a+b)
    # (front) or m_s a/(a+b) (rear), whatever the other axle and the delay.
    law = Law("viscous", 800.0)
    model = build_half_ride(DECOUPLED, ROT.parameters, EHA.parameters, law)
    half = ride_metrics(model, "C", V)
    front = ride_metrics(
        build_ride(
            QuarterCar(m_s=1200 * 1.5 / 2.7, m_u=45, k_s=28e3, k_t=2e5, c_s=1800),
            ROT.parameters,
            law,
        ),
        "C",
        V,
    )
    rear = ride_metrics(
        build_ride(
            QuarterCar(m_s=1200 * 1.2 / 2.7, m_u=40, k_s=24e3, k_t=2e5, c_s=1600),
            EHA.parameters,
            law,
        ),
        "C",
        V,
    )
    assert_allclose(half.suspension_deflection_rms, front.suspension_deflection_rms, rtol=1e-10)
    assert_allclose(half.dynamic_tyre_load_rms, front.dynamic_tyre_load_rms, rtol=1e-10)
    assert_allclose(
        half.other_rms["suspension_deflection_rear"], rear.suspension_deflection_rms, rtol=1e-10
    )
    assert_allclose(
        half.other_rms["dynamic_tyre_load_rear"], rear.dynamic_tyre_load_rms, rtol=1e-10
    )
    f = np.logspace(-1, 2, 20)
    assert_allclose(
        transmissibility(model, "suspension_deflection", f, V),
        transmissibility(
            build_ride(
                QuarterCar(m_s=1200 * 1.5 / 2.7, m_u=45, k_s=28e3, k_t=2e5, c_s=1800),
                ROT.parameters,
                law,
            ),
            "suspension_deflection",
            f,
        ),
        rtol=1e-9,
    )


@pytest.mark.parametrize("law", [Law("viscous", 1000.0), Law("skyhook", 2000.0)])
def test_the_delay_is_exact_lyapunov_against_spectral(law):
    model = build_half_ride(half_car("passenger-half"), ROT.parameters, EHA.parameters, law)
    exact = ride_metrics(model, "C", V)
    spectral = ride_metrics(model, "C", V, method="spectral", n_band=(1e-6, 1e3))
    # Every metric, the road's power too (its rear term carries the delay).
    compared = 0
    for field in dataclasses.fields(exact):
        value = getattr(exact, field.name)
        if isinstance(value, float):
            assert_allclose(getattr(spectral, field.name), value, rtol=2e-3, err_msg=field.name)
            compared += 1
    assert compared == 15
    assert_allclose(
        spectral.other_rms["pitch_acceleration"], exact.other_rms["pitch_acceleration"], rtol=2e-3
    )
    # Without the delay the answer differs: the cross term matters.
    instant = ride_metrics(replace(model, lags=(0.0, 0.0)), "C", V)
    assert (
        abs(instant.other_rms["pitch_acceleration"] / exact.other_rms["pitch_acceleration"] - 1)
        > 0.1
    )


def test_heave_cancels_where_the_wheelbase_is_half_a_wavelength():
    # A symmetric car (a = b, identical axles) bounces without pitching; at
    # f = V / (2 L) the rear input is the front one inverted, so no heave.
    car = HalfCar(
        m_s=1000.0,
        I_y=900.0,
        a=1.3,
        b=1.3,
        m_uf=40,
        m_ur=40,
        k_sf=25e3,
        k_sr=25e3,
        k_tf=2e5,
        k_tr=2e5,
        c_sf=1500,
        c_sr=1500,
    )
    model = build_half_ride(car, ROT.parameters, ROT.parameters, Law("viscous", 800.0))
    f_cancel = V / (2 * car.wheelbase)
    heave = np.abs(transmissibility(model, "body_acceleration", [f_cancel, 1.3 * f_cancel], V))
    assert heave[0] < 1e-9 * heave[1]


def test_time_domain_half_car_with_the_exact_rear_road():
    from emdamper.vehicle import random_road, simulate_ride

    car = half_car("passenger-half")
    model = build_half_ride(car, ROT.parameters, ROT.parameters, Law("viscous", 1000.0))
    # 400 s on the band 1e-4 to 5 cycles/m (up to 100 Hz at 20 m/s), against
    # the spectral route on the same band. Over 24 seeds (0-11, 100-111) the
    # relative errors scatter by 0.12 % (heave), 0.09 % (pitch) and 0.25 %
    # (rear deflection) around biases below 0.08 %: each bound is four
    # standard deviations plus the bias.
    band = (1e-4, 5.0)
    exact = ride_metrics(model, "C", V, n_band=band, method="spectral")
    front = random_road("C", V, 400.0, 1e-3, seed=3, n_band=band)
    rear = random_road("C", V, 400.0, 1e-3, seed=3, n_band=band, delay=car.wheelbase / V)
    rms = simulate_ride(model, front, rear=rear).rms(settle=5.0)
    assert_allclose(rms["body_acceleration"], exact.body_acceleration_rms, rtol=6e-3)
    assert_allclose(rms["pitch_acceleration"], exact.other_rms["pitch_acceleration"], rtol=5e-3)
    assert_allclose(
        rms["suspension_deflection_rear"],
        exact.other_rms["suspension_deflection_rear"],
        rtol=1.1e-2,
    )
    # The delayed record is the same road: x_rear(t) = x_front(t - L/V), exactly.
    shift = round(car.wheelbase / V / 1e-3)
    assert_allclose(
        rear.displacement[shift + 1000 : shift + 2000],
        front.displacement[1000:2000],
        rtol=0,
        atol=1e-12,
    )


def test_half_car_files_and_checks(tmp_path):
    text = (
        'm_s = "1200 kg"\nI_y = "1800 kg m^2"\na = "1.2 m"\nb = 1.5\nm_uf = 45\nm_ur = 40\n'
        'k_sf = "28 kN/m"\nk_sr = 24e3\nk_tf = 2e5\nk_tr = 2e5\nc_sf = 1800\n'
    )
    car = vehicle_from_toml(text, "car")
    assert isinstance(car, HalfCar)
    assert car.k_sf == 28e3
    assert car.c_sr == 0.0
    with pytest.raises(InputError, match="missing key k_tr"):
        vehicle_from_toml(text.replace("k_tr = 2e5\n", ""), "car", "car.toml")
    with pytest.raises(InputError, match=r"I_y = -1\.0 kg m"):
        HalfCar(m_s=1, I_y=-1, a=1, b=1, m_uf=1, m_ur=1, k_sf=1, k_sr=1, k_tf=1, k_tr=1)
    with pytest.raises(InputError, match="unknown half car"):
        half_car("bus")
    assert_allclose(sum(car.static_loads), (1200 + 45 + 40) * 9.80665, rtol=1e-12)
    assert math.isclose(car.wheelbase, 2.7)


def test_limited_machines_at_both_axles():
    from emdamper.simulation import Limits
    from emdamper.vehicle import random_road, simulate_ride

    car = half_car("passenger-half")
    model = build_half_ride(car, ROT.parameters, EHA.parameters, Law("skyhook", 2500.0))
    loop = model.open_loop
    assert loop.suffixes == ("", "_rear")
    assert loop.laws.shape == (2, model.A.shape[0])
    # The open loop with both laws closed again is the loop itself, exactly.
    k = model.B.shape[1]
    assert_allclose(
        loop.A + loop.B[:, k::2] @ loop.laws, model.A, rtol=0, atol=1e-12 * np.abs(model.A).max()
    )
    road = random_road("C", V, 10.0, 1e-3, seed=2)
    limits = Limits(force=150.0, power=300.0, coulomb=10.0)
    limited = simulate_ride(model, road, limits=limits, speed=V)
    for suffix in ("", "_rear"):
        force = limited.signals["actuator_force" + suffix]
        assert np.max(np.abs(force)) <= 150.0
        assert np.max(np.abs(force)) == pytest.approx(150.0)  # the limit is reached
        friction = np.abs(limited.signals["friction_force" + suffix])
        assert np.max(friction) <= 10.0
    # Unlimited, the engine converges to the linear run at second order, at
    # both axles and in pitch (the rear road delayed exactly as in the linear run).
    errors = []
    for dt in (1e-3, 5e-4):
        r = random_road("C", V, 10.0, dt, seed=2, n_band=(0.011, 2.0))
        linear = simulate_ride(model, r, speed=V).signals
        free = simulate_ride(model, r, limits=Limits(force=1e12), speed=V).signals
        errors.append(
            [
                np.max(np.abs(free[key] - linear[key]))
                for key in (
                    "pitch_acceleration",
                    "actuator_force",
                    "actuator_force_rear",
                    "absorber_force",
                    "absorber_force_rear",
                )
            ]
        )
        # A limited run reports every signal of the linear one, and the friction.
        assert set(free) - set(linear) == {"friction_force", "friction_force_rear"}
        assert set(linear) <= set(free)
    assert np.all(np.array(errors[0]) / np.array(errors[1]) > 3)
    assert np.max(errors[1][0]) < 1e-3 * np.max(np.abs(linear["pitch_acceleration"]))


def test_a_half_car_with_one_absorber_limits_only_that_machine():
    from emdamper.simulation import Limits
    from emdamper.vehicle import random_road, simulate_ride

    car = half_car("passenger-half")
    model = build_half_ride(car, "ideal", ROT.parameters, Law("viscous", 1500.0))
    assert model.open_loop.suffixes == ("_rear",)
    road = random_road("C", V, 5.0, 1e-3, seed=3)
    run = simulate_ride(model, road, limits=Limits(force=100.0), speed=V)
    assert np.max(np.abs(run.signals["actuator_force_rear"])) <= 100.0
    # The ideal front actuator is not a limited machine: it asks more.
    assert np.max(np.abs(run.signals["actuator_force"])) > 100.0
    # A vehicle without absorbers has no machine to limit.
    passive = build_half_ride(car, None, None)
    with pytest.raises(InputError, match="limits need a vehicle with an absorber"):
        simulate_ride(
            passive, random_road("C", V, 1.0, 1e-3, seed=3), limits=Limits(force=1.0), speed=V
        )


def _wk_reference(model, car, speed, road_g0=256e-6):
    # An independent route: the body acceleration's spectral integral with the
    # rear road delayed by wheelbase / speed, from the model's matrices and
    # the car's geometry (not from the model's own delays), through Wk.
    from emdamper.vehicle import N0, weighting

    f = np.logspace(-3, 4, 40001)
    s = 2j * np.pi * f
    n = model.A.shape[-1]
    x = np.linalg.solve(
        s[:, None, None] * np.eye(n) - model.A, np.broadcast_to(model.B, (f.size, n, 2))
    )
    C, D = model.outputs["body_acceleration"]
    delay = np.exp(-s * car.wheelbase / speed)
    h = (x[:, :, 0] @ C + D[0]) + (x[:, :, 1] @ C + D[1]) * delay
    white = 4 * np.pi**2 * road_g0 * N0**2 * speed  # one-sided road-speed PSD
    density = np.abs(h * weighting("Wk")(f)) ** 2 * white
    return np.sqrt(np.trapezoid(density * f, np.log(f)))


def test_the_speed_is_given_once_to_the_analysis():
    # The model keeps the geometry; each analysis takes the speed. Before,
    # a half car built at 20 m/s and analysed at 30 m/s was silently off.
    car = half_car("passenger-half")
    model = build_half_ride(car, ROT.parameters, EHA.parameters, Law("skyhook", 2000.0))
    assert model.lags == (0.0, car.wheelbase)
    values = {}
    for speed in (20.0, 30.0):
        values[speed] = ride_metrics(model, "C", speed).weighted_body_acceleration_rms
        assert_allclose(values[speed], _wk_reference(model, car, speed), rtol=1e-4)
    # The delay matters: the same car with both wheels on the same road at
    # once rides otherwise (at any speed; its RMS scales as sqrt(V) alone).
    together = replace(model, lags=(0.0, 0.0))
    for speed in (20.0, 30.0):
        alike = ride_metrics(together, "C", speed).weighted_body_acceleration_rms
        assert abs(values[speed] / alike - 1) > 0.05
    with pytest.raises(InputError, match=r"speed .*m/s.*the rear wheel"):
        transmissibility(model, "body_acceleration", [1.0])
    f_cancel = 20.0 / (2 * car.wheelbase)
    # The delay is lags / speed: twice the distance at twice the speed is the same.
    assert_allclose(
        transmissibility(model, "body_acceleration", [f_cancel], speed=20.0),
        transmissibility(
            replace(model, lags=(0.0, 2 * car.wheelbase)),
            "body_acceleration",
            [f_cancel],
            speed=40.0,
        ),
        rtol=1e-12,
    )


def test_a_time_run_takes_the_speed_or_the_rear_record_and_nothing_silently():
    from emdamper.vehicle import build_ride, quarter_car, random_road, simulate_ride

    car = half_car("passenger-half")
    model = build_half_ride(car, None, None)
    front = random_road("C", V, 2.0, 1e-3, seed=3)
    rear = random_road("C", V, 2.0, 1e-3, seed=3, delay=car.wheelbase / V)
    with pytest.raises(InputError, match=r"speed \[m/s\] is needed"):
        simulate_ride(model, front)
    with pytest.raises(InputError, match="not both"):
        simulate_ride(model, front, rear=rear, speed=V)
    one = simulate_ride(model, front, rear=rear).signals["pitch_acceleration"]
    other = simulate_ride(model, front, speed=V).signals["pitch_acceleration"]
    # The interpolated rear road is zero before the record starts; after the
    # delay both runs see the same road, and the same pitch once settled.
    late = slice(1500, None)
    assert_allclose(other[late], one[late], rtol=0, atol=2e-2 * np.max(np.abs(one)))
    with pytest.raises(InputError, match="one road input"):
        simulate_ride(build_ride(quarter_car("matlab"), None), front, rear=rear)
