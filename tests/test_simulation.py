import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy import signal

from emdamper import EHA, ROT, InputError, Parameters, evaluate, state_space
from emdamper.machine import Machine, shunted_impedance
from emdamper.simulation import (
    Limits,
    band_limited_noise,
    check_time,
    multisine,
    ramp,
    simulate,
    sine,
    step,
    sweep,
)
from strategies import log_uniform, parameters
from tolerances import NUMERIC, SIMULATION

MACHINE = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60, current_limit=50.0)


def steady_state_error(p, quantity_c_a, frequency_hz, dt, hold="foh", **kwargs):
    omega = 2 * np.pi * frequency_hz
    t = np.arange(0, 6.0, dt)
    v = 0.1 * np.cos(omega * t)
    run = simulate(p, t, velocity=v, c_a=quantity_c_a, hold=hold, **kwargs)
    ct = evaluate(p, "c_t", 1j * omega, quantity_c_a, kwargs.get("closure", "free-end"))
    expected = -(ct * 0.1 * np.exp(1j * omega * t)).real
    late = t > 5.0
    return np.max(np.abs(run.signals["F"][late] - expected[late])) / np.max(np.abs(expected))


@pytest.mark.parametrize("device", [EHA, ROT], ids=["EHA", "ROT"])
@pytest.mark.parametrize("closure", ["free-end", "machine"])
def test_sinusoidal_steady_state_matches_the_transfer_function(device, closure):
    # First-order hold of a sampled cosine: error ~ (omega h)^2 / 8.
    error = steady_state_error(device.parameters, 1500.0, 7.0, 1e-4, closure=closure)
    assert error < 3e-6


def test_zero_order_hold_error_is_first_order():
    coarse = steady_state_error(ROT.parameters, 0.0, 7.0, 2e-4, hold="zoh")
    fine = steady_state_error(ROT.parameters, 0.0, 7.0, 1e-4, hold="zoh")
    assert 1.7 < coarse / fine < 2.3


@pytest.mark.parametrize("hold", ["foh", "zoh"])
@pytest.mark.parametrize("device", [EHA, ROT], ids=["EHA", "ROT"])
def test_states_match_scipy_lsim_with_the_same_hold(device, hold):
    p = device.parameters
    record = band_limited_noise(0.2, 0.5, 40.0, 2.0, 1e-3, seed=3)
    ss = state_space(p, 800.0)
    _, y, x = signal.lsim(
        (ss.A, ss.B, ss.C, ss.D), record.velocity, record.time, interp=hold == "foh"
    )
    run = simulate(p, record.time, velocity=record.velocity, c_a=800.0, hold=hold)
    scale = np.max(np.abs(y))
    assert np.max(np.abs(run.signals["F"] - y)) <= 1e-9 * scale
    assert_allclose(run.signals["delta"], x[:, 0], rtol=0, atol=1e-9 * np.max(np.abs(x[:, 0])))


def test_holds_are_exact_for_their_own_inputs():
    # A ramp is linear between any samples and a step is constant: the first-
    # and zero-order holds then give the same states whatever the step.
    p = EHA.parameters
    for hold, build in (
        ("foh", lambda dt: ramp(0.5, 1.0, dt)),
        ("zoh", lambda dt: step(0.3, 0.0, 1.0, dt)),
    ):
        coarse, fine = build(1e-2), build(1e-3)
        a = simulate(p, coarse.time, velocity=coarse.velocity, hold=hold, c_a=100.0)
        b = simulate(p, fine.time, velocity=fine.velocity, hold=hold, c_a=100.0)
        assert_allclose(
            a.signals["F"],
            b.signals["F"][::10],
            rtol=1e-10,
            atol=1e-10 * np.abs(b.signals["F"]).max(),
        )


@pytest.mark.parametrize("device", [EHA, ROT], ids=["EHA", "ROT"])
def test_step_response_settles_at_the_dc_gain(device):
    p = device.parameters
    run = simulate(p, np.arange(0, 30.0, 1e-3), velocity=np.full(30000, 0.2), c_a=700.0, hold="zoh")
    c_t_dc = evaluate(p, "c_t", 0.0, 700.0).real
    assert_allclose(run.signals["F"][-1], -c_t_dc * 0.2, **SIMULATION)


def test_superposition():
    p = ROT.parameters
    t = np.arange(0, 1.0, 1e-3)
    u1, u2 = np.sin(13 * t), band_limited_noise(0.1, 1, 50, 0.999, 1e-3, seed=1).velocity
    f1 = np.cos(7 * t) * 100.0
    one = simulate(p, t, velocity=u1, actuator_force=f1, c_a=300.0).signals["F"]
    two = simulate(p, t, velocity=u2, c_a=300.0).signals["F"]
    both = simulate(p, t, velocity=2 * u1 - 3 * u2, actuator_force=2 * f1, c_a=300.0).signals["F"]
    assert_allclose(both, 2 * one - 3 * two, rtol=0, atol=1e-11 * np.abs(both).max())


@settings(max_examples=25)
@given(
    parameters(zero_damping=False),
    st.sampled_from(["foh", "zoh"]),
    st.sampled_from(["free-end", "machine"]),
    log_uniform(1.0, 1e4),
    st.integers(0, 2**32 - 1),
)
def test_energy_balance_closes_at_every_step(p, hold, closure, c_a, seed):
    record = band_limited_noise(0.3, 0.5, 30.0, 1.0, 1e-3, seed=seed)
    run = simulate(p, record.time, velocity=record.velocity, c_a=c_a, closure=closure, hold=hold)
    # Rounding bound: the balance closes to 1e-12 of the throughput for about
    # 99 % of such devices; those with a mode some 500 times faster than the
    # step reach 3e-11 (the per-step energy forms of a stiff exponential).
    throughput = sum(np.max(np.abs(e)) for e in run.energy.values())
    assert np.max(np.abs(run.balance_residual)) <= 1e-10 * throughput
    assert run.summary()["balance_residual"] <= 1e-10


def test_energy_terms_are_integrals_of_the_powers():
    p = EHA.parameters
    record = sine(0.02, 3.0, 2.0, 1e-4)
    run = simulate(p, record.time, velocity=record.velocity, c_a=1000.0)
    for name, power in run.power.items():
        trapezoid = np.concatenate([[0.0], np.cumsum(0.5 * 1e-4 * (power[1:] + power[:-1]))])
        scale = np.max(np.abs(run.energy[name])) + 1e-30
        assert np.max(np.abs(trapezoid - run.energy[name])) <= 1e-5 * scale, name
    assert np.all(run.energy["dissipated_eq"][1:] > 0)
    # The stored-energy rate integrates to the change of stored energy.
    stored_change = run.stored_energy - run.stored_energy[0]
    assert np.max(np.abs(run.energy["stored_rate"] - stored_change)) <= 1e-9 * np.max(
        np.abs(stored_change)
    )
    # The power terms of the model balance instantaneously, too.
    total = sum(run.balance[k] * v for k, v in run.power.items())
    stored_rate = np.gradient(run.stored_energy, 1e-4)
    assert np.max(np.abs(total - stored_rate)[10:-10]) <= 1e-4 * np.max(
        np.abs(run.power["suspension"])
    )


def test_displacement_input_reproduces_the_stroke():
    p = ROT.parameters
    record = sine(0.01, 4.0, 1.0, 1e-3)
    zoh = simulate(p, record.time, displacement=record.displacement, hold="zoh")
    assert_allclose(zoh.signals["stroke"], record.displacement, rtol=0, atol=1e-15)
    foh = simulate(p, record.time, displacement=record.displacement, hold="foh")
    exact = simulate(p, record.time, velocity=record.velocity, hold="foh")
    assert np.max(np.abs(foh.signals["F"] - exact.signals["F"])) <= 1e-3 * np.max(
        np.abs(exact.signals["F"])
    )


def test_initial_state_decays_freely():
    from scipy.linalg import expm

    p = ROT.parameters
    t = np.arange(0, 0.5, 1e-4)
    run = simulate(p, t, velocity=np.zeros_like(t), initial_state=[0.0, 1.0])
    # Closed form of the free response: x(t) = e^{A t} x0.
    expected = expm(state_space(p).A * t[-1]) @ [0.0, 1.0]
    assert_allclose(
        [run.signals["delta"][-1], run.signals["v_eq"][-1]], expected, rtol=1e-8, atol=1e-15
    )
    # With no input power, everything stored at the start is dissipated.
    dissipated = sum(run.energy[k][-1] for k, s in run.balance.items() if s < 0)
    assert_allclose(dissipated, run.stored_energy[0] - run.stored_energy[-1], rtol=1e-10)
    assert_allclose(run.stored_energy[0], 0.5 * 5.6 * 1.0**2, rtol=1e-15)
    # Every sample, not only the last, and the same on the nonlinear engine
    # (a limit that never binds): both start from the given state.
    from emdamper.simulation import Limits

    A = state_space(p).A
    for k in (0, 1, 7, t.size // 2):
        expected = expm(A * t[k]) @ [0.0, 1.0]
        assert_allclose(
            [run.signals["delta"][k], run.signals["v_eq"][k]], expected, rtol=1e-8, atol=1e-15
        )
    assert run.signals["v_eq"].shape == t.shape
    limited = simulate(
        p, t, velocity=np.zeros_like(t), initial_state=[0.0, 1.0], limits=Limits(force=1e9)
    )
    for key in ("delta", "v_eq"):
        assert_allclose(limited.signals[key], run.signals[key], rtol=1e-9, atol=1e-15)


def test_batch_of_devices_and_records_matches_single_runs():
    family = Parameters(
        m_eq=np.array([[5.6], [50.0]]),
        c_eq=250.0,
        c_1=np.array([[math.inf], [1e4]]),
        c_m=50.0,
        k_m=2e5,
    )
    t = np.arange(0, 0.5, 1e-3)
    records = np.stack([np.sin(20 * t), np.cos(31 * t), 0.1 * t])
    batch = simulate(family, t, velocity=records, c_a=400.0)
    assert batch.signals["F"].shape == (2, 3, t.size)
    for i in range(2):
        for j in range(3):
            single = simulate(family[i, 0], t, velocity=records[j], c_a=400.0)
            assert_allclose(batch.signals["F"][i, j], single.signals["F"], **NUMERIC)
            assert_allclose(
                batch.energy["suspension"][i, j], single.energy["suspension"], **NUMERIC
            )


def test_shunted_machine_time_domain_matches_its_impedance():
    p = ROT.parameters
    f, dt = 8.0, 2e-5
    omega = 2 * np.pi * f
    t = np.arange(0, 3.0, dt)
    for R_ext in (0.0, 1.0, 20.0):
        run = simulate(
            p, t, velocity=0.1 * np.cos(omega * t), machine=MACHINE, mode="shunt", R_ext=R_ext
        )
        expected = -(
            shunted_impedance(p, MACHINE, R_ext, 1j * omega) * 0.1 * np.exp(1j * omega * t)
        ).real
        late = t > 2.0
        assert np.max(np.abs(run.signals["F"][late] - expected[late])) <= 1e-6 * np.max(
            np.abs(expected)
        )
        summary = run.summary()
        assert summary["balance_residual"] < 1e-9
        if R_ext > 0:
            assert 0 < summary["efficiency"] < 1
            assert_allclose(summary["energy_harvested"], run.energy["harvested"][-1])


def test_open_and_short_circuit_damping():
    s = np.array([0.0])
    short = shunted_impedance(EHA.parameters, MACHINE, 0.0, s)
    open_ = shunted_impedance(EHA.parameters, MACHINE, math.inf, s)
    assert_allclose(open_, evaluate(EHA.parameters, "H_v", 0.0), rtol=1e-12)
    c_short = MACHINE.short_circuit_damping
    assert_allclose(c_short, 0.5 * 0.5 / ((0.5 / 60) ** 2 * 0.2), rtol=1e-14)
    expected = 1.0 / (1.0 / (EHA.parameters.c_eq + c_short) + 1.0 / EHA.parameters.c_1)
    assert_allclose(short, expected, rtol=1e-12)


def test_current_loop_tends_to_the_ideal_source():
    p = ROT.parameters
    t = np.arange(0, 1.0, 2e-5)
    v = 0.1 * np.cos(2 * np.pi * 8 * t)
    ideal = simulate(p, t, velocity=v, c_a=1000.0).signals["F"]
    errors = []
    for bandwidth in (1e3, 1e4):
        machine = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60, bandwidth_hz=bandwidth)
        run = simulate(p, t, velocity=v, c_a=1000.0, machine=machine, mode="current")
        errors.append(np.max(np.abs(run.signals["F"] - ideal)))
        summary = run.summary()
        assert summary["balance_residual"] < 1e-9
        assert summary["energy_copper"] > 0
    assert errors[1] < errors[0] / 5


def test_current_limit_is_never_exceeded():
    p = ROT.parameters
    t = np.arange(0, 0.5, 1e-4)
    run = simulate(
        p, t, velocity=0.5 * np.sin(2 * np.pi * 10 * t), c_a=3000.0, machine=MACHINE, mode="current"
    )
    assert np.max(np.abs(run.signals["current"])) <= MACHINE.current_limit * (1 + 1e-12)


def nonlinear_run(dt, limits):
    t = np.arange(round(1.0 / dt) + 1) * dt
    return simulate(
        ROT.parameters, t, velocity=0.3 * np.sin(2 * np.pi * 5 * t), c_a=3000.0, limits=limits
    )


def test_nonlinear_engine_converges_at_second_order():
    limits = Limits(force=300.0, power=150.0, coulomb=20.0, coulomb_speed=1e-2)
    reference = nonlinear_run(1e-4 / 16, limits).signals["F"]
    errors = []
    for dt in (4e-4, 2e-4, 1e-4):
        stride = round(dt / (1e-4 / 16))
        errors.append(np.max(np.abs(nonlinear_run(dt, limits).signals["F"] - reference[::stride])))
    assert errors[0] / errors[1] > 3
    assert errors[1] / errors[2] > 3


def test_limits_hold_and_energy_still_balances():
    limits = Limits(force=250.0, power=100.0, coulomb=15.0)
    run = nonlinear_run(1e-4, limits)
    force, speed = run.signals["F_a"], run.signals["v_eq"]
    assert np.max(np.abs(force)) <= 250.0
    assert np.max(np.abs(force * speed)) <= 100.0 * (1 + 1e-12)
    assert np.max(np.abs(run.signals["F_f"])) <= 15.0
    assert run.summary()["balance_residual"] < 1e-9
    assert run.energy["friction"][-1] < 0


def test_time_must_be_uniform_relative_to_the_step():
    t = np.arange(10**6) * 1e-3
    assert check_time(np.round(t, 9)) == pytest.approx(1e-3, rel=1e-12)
    with pytest.raises(InputError, match=r"time is not uniform: the step from time\[4\]"):
        check_time(np.delete(np.arange(10) * 1e-3, 5))
    with pytest.raises(InputError, match="time must increase"):
        check_time([1.0, 0.5, 0.0])
    small = np.arange(5) * 1e-9  # a nanosecond step is fine: the test is relative
    assert check_time(small) == pytest.approx(1e-9)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"velocity": None}, "exactly one of velocity"),
        ({"velocity": np.ones(3)}, "velocity has 3 samples"),
        ({"velocity": np.array([0, np.nan, 0, 0, 0.0])}, "not finite"),
        ({"hold": "cubic"}, "hold = 'cubic'"),
        ({"mode": "shunt"}, "needs a machine"),
        ({"initial_state": [1.0]}, "initial_state must end in 2"),
        ({"c_a": -1.0}, "c_a = -1.0"),
    ],
)
def test_bad_simulation_arguments(kwargs, match):
    arguments = {"velocity": np.zeros(5), **kwargs}
    with pytest.raises(InputError, match=match):
        simulate(ROT.parameters, np.arange(5) * 1e-3, **arguments)


def test_input_builders():
    r = band_limited_noise(0.2, 2.0, 20.0, 10.0, 1e-3, seed=7)
    assert_allclose(np.sqrt(np.mean(r.velocity**2)), 0.2, rtol=1e-12)
    spectrum = np.abs(np.fft.rfft(r.velocity))
    f = np.fft.rfftfreq(r.velocity.size, 1e-3)
    assert np.max(spectrum[(f < 1.9) | (f > 20.1)]) < 1e-9 * np.max(spectrum)
    assert np.array_equal(
        r.velocity, band_limited_noise(0.2, 2.0, 20.0, 10.0, 1e-3, seed=7).velocity
    )
    s = sweep(0.01, 1.0, 10.0, 5.0, 1e-4, kind="linear")
    assert_allclose(
        np.gradient(s.displacement, 1e-4)[100:-100], s.velocity[100:-100], rtol=0, atol=1e-5
    )
    m = multisine([0.01, 0.002], [1.0, 7.0], 2.0, 1e-3)
    assert_allclose(np.gradient(m.displacement, 1e-3)[5:-5], m.velocity[5:-5], rtol=0, atol=2e-4)
    with pytest.raises(InputError, match="Nyquist"):
        band_limited_noise(0.1, 1.0, 600.0, 1.0, 1e-3)
    with pytest.raises(InputError, match="amplitude"):
        sine(-1.0, 1.0, 1.0, 1e-3)


@pytest.mark.parametrize("hold", ["foh", "zoh"])
def test_fast_path_matches_the_full_simulation(hold):
    family = Parameters(
        m_eq=np.array([[5.6], [100.0]]),
        c_eq=250.0,
        c_1=np.array([[math.inf], [1.7e4]]),
        c_m=50.0,
        k_m=2e5,
    )
    records = np.stack(
        [band_limited_noise(0.2, 1, 40, 0.999, 1e-3, seed=s).velocity for s in range(3)]
    )
    t = np.arange(1000) * 1e-3
    full = simulate(family, t, velocity=records, c_a=600.0, hold=hold)
    lean = simulate(
        family, t, velocity=records, c_a=600.0, hold=hold, energy=False, outputs=["F", "v_eq"]
    )
    assert set(lean.signals) == {"F", "v_eq", "velocity"}
    for name in ("F", "v_eq"):
        assert_allclose(
            lean.signals[name],
            full.signals[name],
            rtol=1e-12,
            atol=1e-14 * np.abs(full.signals[name]).max(),
        )
    machine = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60)
    full3 = simulate(
        ROT.parameters, t, velocity=records[0], machine=machine, mode="shunt", R_ext=1.0
    )
    lean3 = simulate(
        ROT.parameters,
        t,
        velocity=records[0],
        machine=machine,
        mode="shunt",
        R_ext=1.0,
        energy=False,
        outputs=["F"],
    )
    assert_allclose(
        lean3.signals["F"],
        full3.signals["F"],
        rtol=1e-12,
        atol=1e-14 * np.abs(full3.signals["F"]).max(),
    )
    with pytest.raises(InputError, match="unknown output 'G'"):
        simulate(ROT.parameters, t, velocity=records[0], outputs=["G"])


def _bad_records():
    # Each case spoils one sample that the fast path's fused pass must find.
    t = np.arange(50) * 1e-3
    v = np.stack([np.sin(2 * np.pi * 5 * t), np.cos(2 * np.pi * 5 * t)])
    late, gap, nan_time = t.copy(), np.delete(np.arange(51) * 1e-3, 30), t.copy()
    late[20] += 1e-5  # 1 % of a step, beyond the 1e-6 tolerance
    nan_time[7] = np.nan
    second = v.copy()
    second[1, 33] = np.nan  # the second record: every record must be probed
    moved = v[0] * 1e-2
    moved[12] = np.inf
    return [
        ("late", late, {"velocity": v}, r"time\[20\]"),
        ("gap", gap, {"velocity": v}, r"time\[30\]"),
        ("nan time", nan_time, {"velocity": v}, r"time\[7\] = nan"),
        ("second record", t, {"velocity": second}, "velocity has a value that is not finite"),
        ("displacement", t, {"displacement": moved}, "displacement has a value that is not"),
    ]


@pytest.mark.parametrize("machine_states", [False, True], ids=["two states", "three states"])
@pytest.mark.parametrize(("case", "t", "motion", "match"), _bad_records(), ids=lambda c: c)
def test_the_fast_path_refuses_what_the_full_route_refuses(case, t, motion, match, machine_states):
    # The fast path checks time and motion inside its recursion; it must
    # raise the full route's error, naming the same sample.
    extra = {}
    if machine_states:
        machine = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60)
        extra = {"machine": machine, "mode": "shunt", "R_ext": 1.0}
    with pytest.raises(InputError, match=match) as full:
        simulate(ROT.parameters, t, **motion, **extra)
    with pytest.raises(InputError, match=match) as fast:
        simulate(ROT.parameters, t, **motion, **extra, energy=False, outputs=["F"])
    assert str(fast.value) == str(full.value)


def test_the_fast_path_passes_rounded_times():
    # Times written with 9 decimals stay within the tolerance, in the fused
    # check as in check_time.
    t = np.round(np.arange(10**4) * 1e-3 + 0.1, 9)
    v = np.sin(2 * np.pi * 3 * t)
    lean = simulate(ROT.parameters, t, velocity=v, energy=False, outputs=["F"])
    assert_allclose(lean.signals["F"], simulate(ROT.parameters, t, velocity=v).signals["F"])


def test_band_limited_noise_refuses_a_band_without_frequencies():
    with pytest.raises(InputError, match="holds no frequency"):
        band_limited_noise(0.1, 0.5, 0.6, 4.0, 1e-3)


def test_a_device_keeps_its_accuracy_beside_a_stiff_one():
    # Each device of a family is sampled with its own step splitting: the
    # ROT beside a device 5e6 times stiffer runs exactly as it runs alone.
    t = np.arange(2001) * 1e-4
    v = 0.1 * np.sin(2 * np.pi * 7 * t) + 0.05 * np.sin(2 * np.pi * 53 * t)
    family = Parameters(
        m_eq=np.array([5.6, 1.0]),
        c_eq=250.0,
        c_1=math.inf,
        c_m=np.array([50.0, 0.1]),
        k_m=np.array([2e5, 1e12]),
    )
    batch = simulate(family, t, velocity=np.broadcast_to(v, (2, t.size)), c_a=500.0)
    alone = simulate(ROT.parameters, t, velocity=v, c_a=500.0)
    for name, values in alone.signals.items():
        assert_allclose(
            batch.signals[name][0],
            values,
            rtol=0,
            atol=1e-14 * np.max(np.abs(values)) + 1e-300,
            err_msg=name,
        )
    residual = batch.summary()["balance_residual"]
    assert residual[0] == alone.summary()["balance_residual"]
    assert np.all(residual < 1e-12)


def test_an_external_resistance_without_a_shunt_is_refused():
    # Nothing a user gives is ignored: R_ext means something only for a shunt.
    from emdamper.machine import Machine
    from emdamper.simulation.plant import build_plant

    machine = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60)
    with pytest.raises(InputError) as refused:
        build_plant(ROT.parameters, machine=machine, mode="current", R_ext=2.0)
    assert str(refused.value) == (
        "R_ext = 2.0 ohm is not allowed with mode = 'current': "
        "only a shunted machine has an external resistance"
    )
    assert build_plant(ROT.parameters, machine=machine, mode="shunt", R_ext=2.0) is not None


@pytest.mark.parametrize("seed", [-1, 1.5, True, "3"])
def test_every_seeded_function_refuses_a_bad_seed_in_one_line(seed):
    from emdamper.identification import synthesize_frequency
    from emdamper.simulation import band_limited_noise
    from emdamper.vehicle import random_road

    calls = [
        lambda: band_limited_noise(0.1, 1.0, 10.0, 1.0, 1e-3, seed),
        lambda: random_road("C", 20.0, 1.0, 1e-3, seed=seed),
        lambda: synthesize_frequency(ROT.parameters, "H_v", [1.0, 2.0], 0.01, seed),
    ]
    for call in calls:
        with pytest.raises(InputError) as refused:
            call()
        assert str(refused.value) == (
            f"seed = {seed!r} is not allowed: seed must be an integer >= 0, None or a "
            "numpy Generator"
        )


def test_a_seed_gives_the_same_numbers_and_a_generator_is_used_as_it_is():
    from emdamper.simulation.signals import random_generator

    assert random_generator(np.int64(7)).random() == random_generator(7).random()
    generator = np.random.default_rng(3)
    assert random_generator(generator) is generator
    assert random_generator(None).random() != random_generator(None).random()


def test_a_record_too_long_for_memory_is_refused_up_front(monkeypatch):
    from emdamper.simulation import signals

    with pytest.raises(InputError) as refused:
        signals.times(1e6, 1e-6)
    assert str(refused.value) == (
        "duration / dt = 1000000.0 s / 1e-06 s makes 1e+12 samples, more than the 5e+07 "
        "a record may have: lengthen dt or shorten the record"
    )
    # The limit itself is allowed, one sample more is not.
    monkeypatch.setattr(signals, "MAX_SAMPLES", 11)
    assert signals.times(1.0, 0.1).size == 11
    with pytest.raises(InputError, match="makes 12 samples"):
        signals.times(1.1, 0.1)


@pytest.mark.parametrize("closure", ["free-end", "machine"])
def test_the_nonlinear_engine_with_limits_that_never_bind_converges_to_the_linear_one(
    closure, monkeypatch
):
    # Independent route: the linear engine, where the law is folded into the
    # plant exactly. The nonlinear engine applies the law sample by sample:
    # fed the free end's speed (an input, held exactly) it is exact; fed the
    # machine's own speed (a state) its force is interpolated over each step,
    # an error of second order in dt. With a force limit no force reaches,
    # the two engines must agree so. A family of three devices (not two: the
    # state count) and short time blocks, so that the state must carry
    # across blocks.
    from emdamper.simulation import Limits, engine, simulate

    original = engine.segments
    monkeypatch.setattr(engine, "segments", lambda b, s: original(b, s, size=700))
    family = Parameters(
        m_eq=np.array([5.6, 20.0, 60.0]),
        c_eq=250.0,
        c_1=np.array([np.inf, 2e4, 8e3]),
        c_m=50.0,
        k_m=2e5,
    )

    def gap(dt):
        t = np.arange(0.0, 2.0, dt)
        x = 0.01 * np.sin(2 * np.pi * 3.0 * t) + 0.004 * np.sin(2 * np.pi * 17.0 * t)
        linear = simulate(family, t, displacement=x, c_a=800.0, closure=closure)
        limited = simulate(
            family, t, displacement=x, c_a=800.0, closure=closure, limits=Limits(force=1e9)
        )
        scale = np.max(np.abs(linear.signals["F"]))
        worst = max(
            np.max(np.abs(limited.signals[n] - linear.signals[n]))
            / np.max(np.abs(linear.signals[n]))
            for n in ("F", "delta", "v_eq")
        )
        return worst, scale, t, x, linear

    coarse, scale, t, x, linear = gap(1e-3)
    if closure == "free-end":
        assert coarse < 1e-12
    else:
        fine = gap(5e-4)[0]
        assert coarse < 5e-3
        assert 0.2 < fine / coarse < 0.3  # second order in dt
    # The law matters: without it (c_a = 0) the force is another.
    bare = simulate(family, t, displacement=x, closure=closure, limits=Limits(force=1e9))
    assert np.max(np.abs(bare.signals["F"] - linear.signals["F"])) > 0.1 * scale
