import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import EHA, ROT, InputError, Parameters, features
from emdamper.vehicle import (
    Law,
    QuarterCar,
    build_ride,
    quarter_car,
    ride_metrics,
    transmissibility,
)

CAR = quarter_car("matlab")


def textbook_body_transmissibility(q, c, f):
    """z_s / z_r of the passive two-mass quarter car with damping c (closed form)."""
    s = 2j * np.pi * f
    body = q.m_s * s**2 + c * s + q.k_s
    wheel = q.m_u * s**2 + c * s + q.k_s + q.k_t
    return q.k_t * (c * s + q.k_s) / (body * wheel - (c * s + q.k_s) ** 2)


def dense(model, road="C", speed=20.0):
    """ride_metrics of one design by SciPy's dense Lyapunov solver, not the compiled route.

    The compiled route is made to decline (as it does for a marginal loop),
    which hands the design to the balanced Bartels-Stewart solver with the
    weighting filters' states appended: an independent route.
    """
    from unittest import mock

    from emdamper.vehicle import metrics

    with mock.patch.object(metrics, "_lyapunov_batch", lambda *_: ({}, {}, np.False_)):
        return ride_metrics(model, road, speed)


def assert_design_matches(batch, index, single, rtol):
    """Every metric of design ``index`` of a batch equals the single design's."""
    assert batch.stable.dtype == np.bool_
    assert batch.stable[index] == single.stable
    assert batch.comfort[index] == single.comfort
    compared = 0
    for field in dataclasses.fields(single):
        value = getattr(single, field.name)
        if isinstance(value, float):
            assert_allclose(
                getattr(batch, field.name)[index],
                value,
                rtol=rtol,
                equal_nan=True,
                err_msg=field.name,
            )
            compared += 1
    assert compared == 15
    for name, value in single.other_rms.items():
        assert_allclose(batch.other_rms[name][index], value, rtol=rtol, err_msg=name)


def test_passive_quarter_car_matches_the_textbook_transmissibility():
    f = np.logspace(-1, 2, 50)
    model = build_ride(CAR, None)
    body = transmissibility(model, "body_acceleration", f)
    assert_allclose(
        body, (2j * np.pi * f) ** 2 * textbook_body_transmissibility(CAR, CAR.c_s, f), rtol=1e-10
    )
    # DC: the car follows the road, so no deflection and no acceleration.
    low = 1e-4
    assert abs(transmissibility(model, "suspension_deflection", low)[0]) < 1e-6
    assert abs(transmissibility(model, "tyre_deflection", low)[0]) < 1e-6


def test_an_ideal_viscous_element_is_a_larger_passive_damper():
    f = np.logspace(-1, 2, 30)
    ideal = build_ride(CAR, "ideal", Law("viscous", 1500.0))
    stiffer = build_ride(QuarterCar(**{**CAR.parameters(), "c_s": CAR.c_s + 1500.0}), None)
    for quantity in ("body_acceleration", "suspension_deflection", "dynamic_tyre_load"):
        assert_allclose(
            transmissibility(ideal, quantity, f), transmissibility(stiffer, quantity, f), rtol=1e-10
        )
    a, b = ride_metrics(ideal, "C", 20.0), ride_metrics(stiffer, "C", 20.0)
    assert_allclose(a.body_acceleration_rms, b.body_acceleration_rms, rtol=1e-10)
    # What the ideal damper takes, c_a E[v^2], is what the extra damping dissipates.
    assert_allclose(
        a.mean_power_harvestable, b.mean_power_dissipated - a.mean_power_dissipated, rtol=1e-9
    )


def test_the_absorber_tends_to_the_ideal_damper():
    # m_eq -> 0, k_m -> inf, c_1 = inf, no internal friction: F -> -c_a v. The
    # internal mode (1.6 MHz) keeps a damping ratio of 0.1 through c_m, or it
    # would sit on the imaginary axis and the loop would not be stable.
    nearly_ideal = Parameters(m_eq=1e-4, c_eq=0.0, c_1=math.inf, c_m=200.0, k_m=1e10)
    absorber = ride_metrics(build_ride(CAR, nearly_ideal, Law("viscous", 1500.0)), "C", 20.0)
    ideal = ride_metrics(build_ride(CAR, "ideal", Law("viscous", 1500.0)), "C", 20.0)
    for key in (
        "body_acceleration_rms",
        "weighted_body_acceleration_rms",
        "suspension_deflection_rms",
        "dynamic_tyre_load_rms",
    ):
        assert_allclose(getattr(absorber, key), getattr(ideal, key), rtol=1e-5, err_msg=key)
    assert_allclose(absorber.mean_power_harvestable, ideal.mean_power_harvestable, rtol=1e-5)


@pytest.mark.parametrize("element", [None, "ideal", EHA.parameters, ROT.parameters])
@pytest.mark.parametrize(
    "law", [Law("viscous", 1000.0), Law("skyhook", 2000.0), Law("hybrid", 1500.0, alpha=0.3)]
)
def test_lyapunov_and_spectral_integration_agree(element, law):
    model = build_ride(CAR, element, law if element is not None else Law())
    exact = ride_metrics(model, "C", 20.0)
    spectral = ride_metrics(model, "C", 20.0, method="spectral", n_band=(1e-6, 1e3))
    for key in (
        "body_acceleration_rms",
        "weighted_body_acceleration_rms",
        "suspension_deflection_rms",
        "dynamic_tyre_load_rms",
        "mean_power_dissipated",
    ):
        assert_allclose(getattr(spectral, key), getattr(exact, key), rtol=2e-3, err_msg=key)


def test_metrics_scale_with_roughness_and_speed():
    model = build_ride(CAR, ROT.parameters, Law("viscous", 1000.0))
    c, d = ride_metrics(model, "C", 20.0), ride_metrics(model, "D", 20.0)
    # One class up is 4x the PSD: every RMS doubles, every mean power is 4x.
    assert_allclose(d.body_acceleration_rms, 2 * c.body_acceleration_rms, rtol=1e-12)
    assert_allclose(d.mean_power_dissipated, 4 * c.mean_power_dissipated, rtol=1e-12)
    fast = ride_metrics(model, "C", 80.0)
    assert_allclose(fast.suspension_deflection_rms, 2 * c.suspension_deflection_rms, rtol=1e-12)
    assert 0 < c.dynamic_load_ratio < 1
    assert c.comfort


def test_a_destabilising_law_is_reported_with_its_mode():
    # The ROT's active band at c_a = 3 kN s/m (Re c_t < 0 from about 32 Hz)
    # destabilises the quarter car under the paper's free-end law; the same
    # gain is stable as an ideal damper and with the machine-speed closure.
    band = features(ROT.parameters, 3000.0)
    model = build_ride(CAR, ROT.parameters, Law("viscous", 3000.0))
    modes = model.unstable_modes()
    assert len(modes) == 1
    assert modes[0]["growth_rate"] > 0
    assert band.active_band_start_hz < modes[0]["frequency_hz"] < band.active_band_end_hz
    metrics = ride_metrics(model, "C", 20.0)
    assert not metrics.stable
    assert math.isnan(metrics.body_acceleration_rms)
    assert metrics.unstable_modes == modes
    assert build_ride(CAR, "ideal", Law("viscous", 3000.0)).unstable_modes() == []
    assert build_ride(CAR, ROT.parameters, Law("viscous", 3000.0, "machine")).unstable_modes() == []


def test_bad_ride_inputs():
    with pytest.raises(InputError, match="law = 'fuzzy'"):
        Law("fuzzy", 1.0)
    with pytest.raises(InputError, match="alpha = 2"):
        Law("hybrid", 1.0, alpha=2.0)
    with pytest.raises(
        InputError, match=r"^the machine-speed closure needs an absorber \(it feeds back v_eq\)$"
    ):
        build_ride(CAR, "ideal", Law("viscous", 1.0, "machine"))
    with pytest.raises(InputError) as raised:
        build_ride(CAR, "eha")  # a preset's name is not a device: load it first
    assert str(raised.value) == "element 'eha' is not allowed: use None, 'ideal' or Parameters"
    with pytest.raises(InputError) as raised:
        build_ride(CAR, None, Law("skyhook", 2500.0))  # a law with nothing to act through
    assert str(raised.value) == (
        "law = skyhook with gain 2500.0 N s/m needs a force element: "
        "give 'ideal' or a device, not None"
    )
    with pytest.raises(InputError, match=r"m_s = -1\.0 kg"):
        QuarterCar(m_s=-1.0, m_u=1.0, k_s=1.0, k_t=1.0)
    with pytest.raises(InputError, match="Lyapunov route needs w = 2"):
        ride_metrics(build_ride(CAR, None), "C", 20.0, w=2.5, method="lyapunov")
    with pytest.raises(InputError, match="quantity = 'wheel'"):
        transmissibility(build_ride(CAR, None), "wheel", [1.0])


def test_time_domain_run_reproduces_the_stationary_metrics():
    from emdamper.vehicle import random_road, simulate_ride

    model = build_ride(CAR, ROT.parameters, Law("viscous", 1500.0))
    # A 400 s realisation on the band 1e-4 to 5 cycles/m (0.002 to 100 Hz at
    # 20 m/s, ten samples per period at the top), against the spectral route
    # on the same band. Tolerances: over 24 seeds (0-11 and 100-111) the
    # relative errors scatter with a standard deviation of 0.07 % (the
    # accelerations and the tyre load), 0.13 % (power dissipated), 0.17 % (the
    # deflection and the power harvested), around a bias of at most 0.12 % from
    # sampling; each bound is four standard deviations plus the bias.
    band = (1e-4, 5.0)
    exact = ride_metrics(model, "C", 20.0, n_band=band, method="spectral")
    road = random_road("C", 20.0, 400.0, 1e-3, seed=11, n_band=band)
    run = simulate_ride(model, road)
    rms = run.rms(settle=5.0)
    for key, rtol in (
        ("body_acceleration", 4e-3),
        ("weighted_body_acceleration", 4e-3),
        ("suspension_deflection", 8e-3),
        ("dynamic_tyre_load", 4e-3),
    ):
        assert_allclose(rms[key], getattr(exact, key + "_rms"), rtol=rtol, err_msg=key)
    dissipated = sum(v for k, v in rms.items() if k.startswith("mean_") and k != "mean_harvest")
    assert_allclose(dissipated, exact.mean_power_dissipated, rtol=7e-3)
    assert_allclose(rms["mean_harvest"], exact.mean_power_harvestable, rtol=8e-3)


def test_events_and_refusals_in_the_time_domain():
    from emdamper.vehicle import bump, simulate_ride

    model = build_ride(CAR, EHA.parameters, Law("skyhook", 2000.0))
    run = simulate_ride(model, bump(0.05, 0.5, 10.0, 8.0, 1e-4))
    # After the bump the car comes back to rest: the slowest pole decays at
    # 1.9 1/s, so 7 s later less than 1e-5 of the peak deflection is left.
    assert (
        abs(run.signals["suspension_deflection"][-1])
        < 1e-4 * np.abs(run.signals["suspension_deflection"]).max()
    )
    # A sine sweep of the road: the suspension follows the transmissibility.
    from emdamper.simulation import sweep

    swept = simulate_ride(model, sweep(0.005, 0.5, 20.0, 20.0, 1e-3, kind="logarithmic"))
    assert np.max(np.abs(swept.signals["suspension_deflection"])) > 0
    unstable = build_ride(CAR, ROT.parameters, Law("viscous", 3000.0))
    with pytest.raises(InputError, match="unstable"):
        simulate_ride(unstable, bump(0.05, 0.5, 10.0, 1.0, 1e-4))


@pytest.mark.parametrize(
    "law", [Law("viscous", 1500.0), Law("skyhook", 2500.0), Law("hybrid", 2000.0, alpha=0.7)]
)
def test_a_batch_of_designs_matches_single_designs(law):
    # The compiled route of a sweep (one Lyapunov equation per design, the
    # weightings through their modes) against the balanced Bartels-Stewart
    # route of one design with the weighting filters' states appended; the
    # family mixes stable and unstable loops.
    rng = np.random.default_rng(4)
    count = 40
    family = Parameters(
        m_eq=10 ** rng.uniform(0.5, 2.0, count),
        c_eq=10 ** rng.uniform(2, 3, count),
        c_1=np.where(rng.uniform(size=count) < 0.5, math.inf, 10 ** rng.uniform(3.5, 5, count)),
        c_m=50.0,
        k_m=10 ** rng.uniform(4.5, 6, count),
    )
    batch = ride_metrics(build_ride(CAR, family, law), "C", 20.0)
    assert batch.body_acceleration_rms.shape == (count,)
    for i in range(count):
        single = dense(build_ride(CAR, family[i], law))
        assert_design_matches(batch, i, single, rtol=1e-9)


#: Every kind of force element and machine mode, for the checks below.
ELEMENTS_AND_MODES = [
    (None, "ideal"),
    ("ideal", "ideal"),
    (EHA.parameters, "ideal"),
    (ROT.parameters, "ideal"),
    (ROT.parameters, "current"),
    (ROT.parameters, "shunt"),
]


def element_model(car, element, mode, law):
    """The loop of ``element`` in ``car`` in machine ``mode`` (a shunt of 0.4 ohm)."""
    from emdamper.machine import Machine

    if mode == "ideal":
        return build_ride(car, element, None if element is None else law)
    machine = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60, current_limit=3.0)
    law = None if mode == "shunt" else law
    return build_ride(car, element, law, machine, mode, 0.4 if mode == "shunt" else None)


@pytest.mark.parametrize(("element", "mode"), ELEMENTS_AND_MODES)
def test_one_quarter_car_by_the_compiled_route_matches_the_dense_solver(element, mode):
    # One design takes the compiled route of a batch and forms every output
    # and power from one stacked product; the dense solver appends the
    # weighting filters' states and forms each term by itself. Every metric,
    # the machine's copper and load included, with a damped tyre.
    car = QuarterCar(m_s=300.0, m_u=45.0, k_s=18e3, k_t=200e3, c_s=400.0, c_tyre=100.0)
    model = element_model(car, element, mode, Law("hybrid", 1800.0, alpha=0.4))
    compiled, reference = ride_metrics(model, "C", 20.0), dense(model)
    assert compiled.stable is True
    assert compiled.comfort == reference.comfort
    for field in dataclasses.fields(compiled):
        value = getattr(compiled, field.name)
        if isinstance(value, float):
            assert_allclose(value, getattr(reference, field.name), rtol=1e-9, err_msg=field.name)
    assert compiled.other_rms.keys() == reference.other_rms.keys()
    for name, value in compiled.other_rms.items():
        assert_allclose(value, reference.other_rms[name], rtol=1e-9, err_msg=name)
    if mode != "ideal":
        assert compiled.mean_power_copper > 0.0
        assert compiled.mean_power_load > 0.0


def test_limited_machine_in_the_vehicle():
    from emdamper.machine import Machine
    from emdamper.simulation import Limits
    from emdamper.vehicle import random_road, simulate_ride

    model = build_ride(CAR, ROT.parameters, Law("skyhook", 2500.0))
    loop = model.open_loop
    # The open loop with the law closed again is the loop itself, exactly.
    assert_allclose(
        loop.A + loop.B[:, 1::2] @ loop.laws,
        model.A,
        rtol=0,
        atol=1e-12 * np.abs(model.A).max(),
    )
    road = random_road("C", 20.0, 10.0, 1e-3, seed=2)
    limited = simulate_ride(model, road, limits=Limits(force=150.0, power=300.0, coulomb=10.0))
    force = limited.signals["actuator_force"]
    assert np.max(np.abs(force)) <= 150.0
    # Unlimited, the engine converges to the linear run at second order.
    errors = []
    for dt in (1e-3, 5e-4):
        r = random_road("C", 20.0, 10.0, dt, seed=2, n_band=(0.011, 2.0))
        linear_run = simulate_ride(model, r)
        free_run = simulate_ride(model, r, limits=Limits(force=1e12))
        linear, free = linear_run.signals, free_run.signals
        # A limited run reports every signal of the linear one, and the friction.
        assert set(free) - set(linear) == {"friction_force"}
        assert set(linear) <= set(free)
        keys = ("body_acceleration", "absorber_force", "actuator_force")
        errors.append([np.max(np.abs(free[key] - linear[key])) for key in keys])
        # The power the machine takes, -F_a v_eq, at the machine's own speed.
        harvest = linear_run.power["harvest"]
        assert np.max(np.abs(free_run.power["harvest"] - harvest)) < 1e-3 * np.max(np.abs(harvest))
    assert np.all(np.array(errors[0]) / np.array(errors[1]) > 3)
    # A machine in current-loop mode, limited at its current limit.
    machine = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60, current_limit=3.0)
    current = build_ride(CAR, ROT.parameters, Law("viscous", 1500.0), machine, "current")
    run = simulate_ride(current, road, limits=Limits(force=machine.force_limit))
    assert np.max(np.abs(run.signals["actuator_force"])) <= machine.force_limit * (1 + 1e-9)


def test_mode_estimates_of_the_quarter_car():
    # The textbook estimates (springs in series for the body, in parallel for
    # the wheel) against the undamped two-mass eigenfrequencies: within 3 %
    # when the wheel is much lighter than the body.
    q = CAR
    K = np.array([[q.k_s, -q.k_s], [-q.k_s, q.k_s + q.k_t]])
    M = np.diag([q.m_s, q.m_u])
    exact = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * np.pi)
    assert_allclose([q.body_frequency_hz, q.wheel_frequency_hz], exact, rtol=3e-2)
    assert 1.0 < q.body_frequency_hz < 1.5
    assert 9.0 < q.wheel_frequency_hz < 15.0


@pytest.mark.parametrize("mode", ["current", "shunt"])
def test_a_batch_with_a_machine_stiff_devices_and_tyre_damping_matches_single_designs(mode):
    # Machine states (a current loop, or a shunt's current), compliance modes
    # far above the vehicle's (up to about 15 kHz), a damped tyre and a 2-D
    # batch: each design of the compiled batch route against the scipy route
    # of one design, which appends the weighting filters' states instead of
    # using their modes. The scipy route loses digits on the stiffest designs
    # (next test), hence 1e-6.
    from emdamper.machine import Machine

    rng = np.random.default_rng(8)
    shape = (3, 5)
    family = Parameters(
        m_eq=10 ** rng.uniform(-1.0, 1.5, shape),
        c_eq=10 ** rng.uniform(2, 3, shape),
        c_1=math.inf,
        c_m=10 ** rng.uniform(0, 2, shape),
        k_m=10 ** rng.uniform(5, 11, shape),
    )
    car = QuarterCar(m_s=300.0, m_u=60.0, k_s=16e3, k_t=190e3, c_s=300.0, c_tyre=150.0)
    machine = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60, current_limit=3.0)
    law = Law("skyhook", 2000.0) if mode == "current" else None
    R_ext = 0.5 if mode == "shunt" else None
    batch = ride_metrics(build_ride(car, family, law, machine, mode, R_ext), "C", 20.0)
    assert batch.body_acceleration_rms.shape == shape
    assert np.all(np.isinf(batch.dynamic_tyre_load_rms))  # the damped tyre passes white road speed
    for index in np.ndindex(shape):
        single = dense(build_ride(car, family[index], law, machine, mode, R_ext))
        assert_design_matches(batch, index, single, rtol=1e-6)


@pytest.mark.slow
def test_the_batch_route_holds_its_digits_on_a_stiff_design():
    # A compliance mode at about 16 kHz over a 1 Hz body mode: against a
    # 40-digit Lyapunov solution (tests/reference.py) of the loop and of the
    # loop with the Wk filter's states appended, the compiled batch route
    # stays within 1e-10. scipy's balanced Bartels-Stewart route of one
    # design was off by 1e-9 here and by 3e-8 on the family of the test
    # above, which is why that test allows 1e-6.
    from emdamper.machine import Machine
    from reference import variance_40_digits

    car = QuarterCar(m_s=300.0, m_u=60.0, k_s=16e3, k_t=190e3, c_s=300.0)
    machine = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60, current_limit=3.0)
    family = Parameters(m_eq=[0.2, 5.0], c_eq=300.0, c_1=math.inf, c_m=10.0, k_m=[2e9, 1e5])
    model = build_ride(car, family, Law("skyhook", 2000.0), machine, "current")
    batch = ride_metrics(model, "C", 20.0)
    single = build_ride(car, family[0], Law("skyhook", 2000.0), machine, "current")
    assert np.max(np.abs(single.poles())) / (2 * math.pi) > 1e4
    intensity = 2 * math.pi**2 * 256e-6 * 0.1**2 * 20.0  # G_v / 2, class C at 20 m/s
    for name, key in (
        ("body_acceleration", "body_acceleration_rms"),
        ("absorber_force", "absorber_force_rms"),
    ):
        exact = math.sqrt(
            variance_40_digits(single.A, single.B[:, 0], intensity, single.outputs[name][0])
        )
        assert_allclose(getattr(batch, key)[0], exact, rtol=1e-10, err_msg=key)
    A, B, rows = single.weighted(("Wk",))
    exact = math.sqrt(variance_40_digits(A, B[:, 0], intensity, rows["Wk"][0]))
    assert_allclose(batch.weighted_body_acceleration_rms[0], exact, rtol=1e-10)


def test_a_vehicle_family_broadcasts_against_a_device_family():
    # Suspension designs (c_s, m_u, with tyre damping, so the road enters
    # each design differently) times absorber designs, in one call; each
    # against the single design it indexes.
    vehicles = QuarterCar(
        m_s=300.0,
        m_u=np.array([35.0, 50.0, 65.0, 80.0]),
        k_s=16e3,
        k_t=190e3,
        c_s=np.array([[0.0], [500.0], [1500.0]]),
        c_tyre=200.0,
    )
    assert vehicles.shape == (3, 4)
    devices = Parameters(m_eq=[[5.0], [20.0], [40.0]], c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=3e5)
    law = Law("viscous", 1000.0)
    batch = ride_metrics(build_ride(vehicles, devices, law), "C", 20.0)
    assert batch.weighted_body_acceleration_rms.shape == (3, 4)
    for index in np.ndindex(3, 4):
        single = dense(build_ride(vehicles[index], devices[index[0], 0], law))
        assert_design_matches(batch, index, single, rtol=1e-9)
    # The passive vehicles alone, a family without a device.
    passive = ride_metrics(build_ride(vehicles, None), "C", 20.0)
    one = ride_metrics(build_ride(vehicles[2, 3], None), "C", 20.0)
    assert_allclose(passive.body_acceleration_rms[2, 3], one.body_acceleration_rms, rtol=1e-9)
    with pytest.raises(InputError, match=r"shape \(3,\) and a vehicle family of shape \(3, 4\)"):
        build_ride(
            vehicles, Parameters(m_eq=[1.0, 2.0, 3.0], c_eq=1.0, c_1=math.inf, c_m=1.0, k_m=1e5)
        )
    assert np.array_equal(build_ride(vehicles, devices, law).stable(), batch.stable)
    with pytest.raises(InputError, match="unstable_modes takes one design"):
        build_ride(vehicles, devices, law).unstable_modes()
    with pytest.raises(InputError, match=r"m_u = -1.0 kg"):
        QuarterCar(m_s=300.0, m_u=[40.0, -1.0], k_s=16e3, k_t=190e3)
    with pytest.raises(InputError, match="do not broadcast"):
        QuarterCar(m_s=[300.0, 400.0], m_u=[40.0, 50.0, 60.0], k_s=16e3, k_t=190e3)


def test_transmissibilities_of_a_batch_are_those_of_each_design():
    # A vehicle family (per-design road entry, through the tyre damping)
    # against a device family: every design's response at once, frequencies
    # last; fewer designs than frequencies and as many, which a wrong
    # broadcast would mix up silently.
    vehicles = QuarterCar(m_s=300.0, m_u=[40.0, 60.0, 80.0], k_s=16e3, k_t=190e3, c_tyre=100.0)
    devices = Parameters(m_eq=[[5.0], [30.0]], c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=2e5)
    model = build_ride(vehicles, devices, Law("groundhook", 800.0))
    for frequencies in ([0.5, 2.0, 11.0], np.logspace(-1, 2, 7)):
        for quantity in ("body_acceleration", "dynamic_tyre_load", "absorber_force"):
            batch = transmissibility(model, quantity, frequencies)
            assert batch.shape == (2, 3, len(frequencies))
            for index in np.ndindex(2, 3):
                single = build_ride(
                    vehicles[index[1]], devices[index[0], 0], Law("groundhook", 800.0)
                )
                assert_allclose(
                    batch[index], transmissibility(single, quantity, frequencies), rtol=1e-12
                )


@pytest.mark.slow
def test_the_compiled_covariance_of_dense_random_loops():
    # Away from the vehicle's sparsity: dense random loops of 3 to 8 states,
    # stable (spectrum shifted left) and unstable, against scipy's
    # Bartels-Stewart solution and against the Wk filter's states appended.
    from scipy.linalg import solve_continuous_lyapunov

    from emdamper.vehicle import weighting
    from emdamper.vehicle._kernels import stationary_moments
    from emdamper.vehicle.metrics import _filter_constants

    rng = np.random.default_rng(11)
    modes, kappa, direct = _filter_constants(("Wk", "Wd"))
    Af, Bf, Cf, Df = weighting("Wk").state_space()
    for n in range(3, 9):
        count = 12
        A = rng.normal(size=(count, n, n)) * 10 ** rng.uniform(0, 2, size=(count, 1, 1))
        shift = np.max(np.linalg.eigvals(A).real, axis=-1) + rng.uniform(-1, 1, count)
        A -= shift[:, None, None] * np.eye(n)  # about half of them stable
        b, c = rng.normal(size=(count, n)), rng.normal(size=(count, n))
        P = np.empty((count, n, n))
        weighted = np.empty((count, 2))
        stable = np.empty(count, dtype=bool)
        stationary_moments(A, b, 0.7, c, modes, kappa, direct, 3, P, weighted, stable)
        expected = np.all(np.linalg.eigvals(A).real < 0, axis=-1)
        assert np.array_equal(stable, expected)
        assert 0 < stable.sum() < count
        for k in np.flatnonzero(stable):
            exact = solve_continuous_lyapunov(A[k], -0.7 * np.outer(b[k], b[k]))
            assert_allclose(P[k], exact, rtol=1e-7, atol=1e-9 * np.max(np.abs(exact)))
            big = np.block([[A[k], np.zeros((n, Af.shape[0]))], [Bf @ c[k][None, :], Af]])
            B_big = np.concatenate([b[k], np.zeros(Af.shape[0])])
            C_big = np.concatenate([Df[0, 0] * c[k], Cf[0]])
            full = solve_continuous_lyapunov(big, -0.7 * np.outer(B_big, B_big))
            assert_allclose(weighted[k, 0], C_big @ full @ C_big, rtol=1e-7)
        assert np.all(np.isnan(P[~stable]))
        assert np.all(np.isnan(weighted[~stable]))


def test_indexing_a_batch_gives_the_single_design():
    vehicles = QuarterCar(m_s=300.0, m_u=[40.0, 60.0, 80.0], k_s=16e3, k_t=190e3, c_tyre=100.0)
    devices = Parameters(m_eq=[[5.0], [30.0]], c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=2e5)
    law = Law("viscous", 3000.0)
    batch = build_ride(vehicles, devices, law)
    for index in np.ndindex(2, 3):
        picked = batch[index]
        single = build_ride(vehicles[index[1]], devices[index[0], 0], law)
        for name in ("A", "B", "energy_weights", "harvest"):
            assert_allclose(getattr(picked, name), getattr(single, name), err_msg=name)
        assert_allclose(
            picked.static_loads["dynamic_tyre_load"], single.static_loads["dynamic_tyre_load"]
        )
        for name, (C, D) in single.outputs.items():
            assert_allclose(picked.outputs[name][0], C, err_msg=name)
            assert_allclose(picked.outputs[name][1], D, err_msg=name)
        for name, Q in single.powers.items():
            assert_allclose(picked.powers[name], Q, err_msg=name)
        assert picked.unstable_modes() == single.unstable_modes()
    assert batch[1].A.shape == (3, 6, 6)
    with pytest.raises(InputError, match="one design"):
        batch[0, 0][0]


@pytest.mark.parametrize("method", ["modal", "spectral"])
def test_a_batch_on_a_road_of_any_waviness(monkeypatch, method):
    # w != 2: each band route over the batch against each design's own;
    # also when the batch is too large to hold at once and is taken along
    # its first axis.
    import emdamper.vehicle.band as band_module

    vehicles = QuarterCar(m_s=300.0, m_u=[40.0, 60.0, 80.0], k_s=16e3, k_t=190e3, c_s=300.0)
    devices = Parameters(m_eq=[[5.0], [30.0]], c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=2e5)
    law = Law("skyhook", 1500.0)
    model = build_ride(vehicles, devices, law)
    batch = ride_metrics(model, "C", 20.0, w=2.5, method=method)
    assert batch.method == method
    assert batch.body_acceleration_rms.shape == (2, 3)
    monkeypatch.setattr(band_module, "_BUDGET", 1.0)
    taken = ride_metrics(model, "C", 20.0, w=2.5, method=method)
    for index in np.ndindex(2, 3):
        single = ride_metrics(
            build_ride(vehicles[index[1]], devices[index[0], 0], law),
            "C",
            20.0,
            w=2.5,
            method=method,
        )
        assert bool(batch.stable[index]) == single.stable
        for key in (
            "body_acceleration_rms",
            "weighted_body_acceleration_rms",
            "weighted_body_acceleration_rms_wd",
            "dynamic_load_ratio",
            "mean_power_dissipated",
            "mean_power_harvestable",
            "mean_power_road",
        ):
            assert_allclose(
                getattr(batch, key)[index], getattr(single, key), rtol=1e-10, err_msg=key
            )
            assert_allclose(
                getattr(taken, key)[index], getattr(single, key), rtol=1e-10, err_msg=key
            )


def test_a_limited_corner_is_the_stand_alone_absorber_driven_by_its_stroke():
    # Independent route: the absorber engine of emdamper.simulation, driven by
    # the vehicle run's suspension deflection and the machine force it applied,
    # with the same Coulomb friction, gives the same absorber force. The two
    # discretise differently (the car's state vs the stroke's first-order
    # hold); at 0.1 ms they agree to 3e-5 of the peak force.
    from emdamper.simulation import Limits, simulate
    from emdamper.vehicle import random_road, simulate_ride

    model = build_ride(CAR, ROT.parameters, Law("viscous", 1500.0))
    road = random_road("C", 20.0, 5.0, 1e-4, seed=2, n_band=(0.011, 2.0))
    run = simulate_ride(model, road, limits=Limits(force=150.0, coulomb=20.0))
    s = run.signals
    alone = simulate(
        ROT.parameters,
        run.time,
        displacement=s["suspension_deflection"],
        actuator_force=s["actuator_force"],
        limits=Limits(coulomb=20.0),
    )
    peak = np.max(np.abs(s["absorber_force"]))
    assert np.max(np.abs(alone.signals["F"] - s["absorber_force"])) < 2e-4 * peak


@pytest.mark.parametrize("designs_per_chunk", [1, 2, 4])
def test_a_large_batch_on_a_wavy_road_goes_in_chunks_of_designs(monkeypatch, designs_per_chunk):
    # The spectral route: a batch larger than its memory budget goes as many
    # designs at a time as fit (not one by one), with the same numbers as in
    # one piece, for a 1-D and a 2-D batch.
    import emdamper.vehicle.band as module

    devices = Parameters(
        m_eq=np.array([5.0, 12.0, 30.0, 45.0, 60.0]), c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=2e5
    )
    vehicles = QuarterCar(m_s=300.0, m_u=[40.0, 60.0], k_s=16e3, k_t=190e3, c_s=300.0)
    law = Law("skyhook", 1500.0)
    for model in (build_ride(CAR, devices, law), build_ride(vehicles, devices[:, None], law)):
        whole = ride_metrics(model, "C", 20.0, w=2.5, method="spectral")
        n = model.A.shape[-1]
        count = int(200 * math.log10(2.83 / 0.011)) + 2
        rest = math.prod(model.A.shape[1:-2])
        monkeypatch.setattr(module, "_BUDGET", designs_per_chunk * rest * count * n * n)
        calls = []

        def counted(m, *args, calls=calls, original=module.input_responses):
            calls.append(m.A.shape[:-2])
            return original(m, *args)

        monkeypatch.setattr(module, "input_responses", counted)
        chunked = ride_metrics(model, "C", 20.0, w=2.5, method="spectral")
        monkeypatch.undo()
        assert chunked.body_acceleration_rms.shape == model.A.shape[:-2]
        assert len(calls) == math.ceil(5 / designs_per_chunk)
        assert all(shape[0] <= designs_per_chunk for shape in calls)
        for key in ("body_acceleration_rms", "weighted_body_acceleration_rms", "mean_power_road"):
            np.testing.assert_allclose(getattr(chunked, key), getattr(whole, key), rtol=1e-12)


@pytest.mark.parametrize(("element", "mode"), ELEMENTS_AND_MODES)
def test_the_road_puts_in_what_the_car_dissipates_and_the_machine_takes(element, mode):
    # Stationary: the stored energy's mean rate is zero, so the road's mean
    # power (from the tyre force against the road speed) equals the mean
    # dissipation plus the machine's take (from the state's quadratic forms):
    # two independent routes through the covariance, one design and a batch.
    for car in (CAR, QuarterCar(m_s=300.0, m_u=[40.0, 60.0], k_s=16e3, k_t=190e3, c_s=300.0)):
        r = ride_metrics(element_model(car, element, mode, Law("skyhook", 1800.0)), "C", 20.0)
        assert np.all(np.asarray(r.mean_power_road) > 0)
        assert_allclose(
            r.mean_power_road, r.mean_power_dissipated + r.mean_power_machine, rtol=1e-9
        )


def test_the_dense_route_is_the_compiled_one_for_one_quarter_car():
    # SciPy's dense Lyapunov solve against the compiled kernel, every metric;
    # the dense route takes one design and a white road only.
    from emdamper import EHA

    car = quarter_car("passenger")
    for element, law in (
        (EHA.parameters, Law("skyhook", 1500.0)),
        ("ideal", Law("viscous", 900.0)),
    ):
        model = build_ride(car, element, law)
        dense = ride_metrics(model, "B", 25.0, method="dense").as_dict()
        compiled = ride_metrics(model, "B", 25.0).as_dict()
        assert dense.pop("method") == "dense" and compiled.pop("method") == "lyapunov"
        for key, value in compiled.items():
            if isinstance(value, float):
                assert value == pytest.approx(dense[key], rel=1e-9, abs=1e-12), key
            else:
                assert value == dense[key], key
    family = build_ride(car, Parameters(m_eq=[2.0, 5.0], c_eq=300.0, c_1=np.inf, c_m=50.0, k_m=2e5))
    with pytest.raises(
        InputError, match=r"^method = 'dense' takes one design: a batch takes lyapunov$"
    ):
        ride_metrics(family, "C", 20.0, method="dense")
    with pytest.raises(InputError, match="needs w = 2"):
        ride_metrics(build_ride(car, "ideal"), "C", 20.0, w=2.5, method="dense")
