import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import EHA, ROT, InputError, Parameters, evaluate
from emdamper.machine import Machine, shunted_impedance
from emdamper.simulation import Limits, dyno, sinusoidal_power

FREQUENCIES = [0.5, 2.0, 5.0, 12.0]


@pytest.mark.parametrize("device", [EHA, ROT], ids=["EHA", "ROT"])
@pytest.mark.parametrize("c_a", [0.0, 2000.0])
def test_energy_per_cycle_is_pi_omega_x2_re_ct(device, c_a):
    p, X = device.parameters, 0.015
    result = dyno(p, X, FREQUENCIES, c_a=c_a, samples_per_cycle=2048)
    omega = 2 * np.pi * np.array(FREQUENCIES)
    ct = evaluate(p, "c_t", 1j * omega, c_a)
    closed_form = np.pi * omega * X**2 * ct.real
    # The time simulation holds the sampled cosine linearly: error ~ (omega h)^2,
    # relative to the energy scale pi omega X^2 |c_t|.
    scale = np.pi * omega * X**2 * np.abs(ct)
    assert np.all(np.abs(result.energy_per_cycle - closed_form) <= 2e-6 * scale)
    assert_allclose(result.peak_velocity, X * omega, rtol=1e-15)
    # Steady state: the peak force is |c_t| X omega (to the sampling of the cycle).
    assert_allclose(result.peak_force, np.abs(ct) * X * omega, rtol=2e-5)
    assert np.all(result.cycles == 1)


def test_frequency_domain_powers_match_the_dyno():
    p = EHA.parameters
    power = sinusoidal_power(p, 0.02, FREQUENCIES, 1500.0)
    result = dyno(p, 0.02, FREQUENCIES, 1500.0, samples_per_cycle=2048)
    scale = np.abs(power.energy_per_cycle).max()
    assert_allclose(result.energy_per_cycle, power.energy_per_cycle, rtol=0, atol=1e-5 * scale)
    assert_allclose(
        power.mean_power_in * np.array([1 / f for f in FREQUENCIES]),
        power.energy_per_cycle,
        rtol=1e-12,
    )
    # The machine's share: a time run's machine energy over a cycle, divided by the input.
    from emdamper.simulation import simulate

    f = 2.0
    omega = 2 * np.pi * f
    t = np.arange(0, 20.0 + 1e-12, 1.0 / (f * 1000))
    run = simulate(p, t, velocity=0.02 * omega * np.cos(omega * t), c_a=1500.0)
    last = t >= 19.0
    machine = run.energy["machine"][-1] - run.energy["machine"][last][0]
    suspension = run.energy["suspension"][-1] - run.energy["suspension"][last][0]
    share = power.harvest_share[FREQUENCIES.index(f)]
    assert_allclose(-machine / suspension, share, rtol=1e-4)


def test_dyno_with_a_force_limit_settles_and_respects_it():
    result = dyno(ROT.parameters, 0.02, [2.0, 5.0], c_a=3000.0, limits=Limits(force=150.0))
    assert np.all(result.cycles > 1)
    for loop in result.loops:
        # The machine's force stays within the limit, and reaches it.
        assert np.max(np.abs(loop["actuator_force"])) <= 150.0 * (1 + 1e-12)
        assert np.max(np.abs(loop["actuator_force"])) == pytest.approx(150.0, rel=1e-3)
    unlimited = dyno(ROT.parameters, 0.02, [2.0, 5.0], c_a=3000.0)
    assert np.max(np.abs(unlimited.loops[0]["actuator_force"])) > 150.0
    assert np.all(result.energy_per_cycle < unlimited.energy_per_cycle)


def test_dyno_of_a_shunted_machine():
    machine = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60)
    result = dyno(
        ROT.parameters,
        0.01,
        [3.0],
        machine=machine,
        mode="shunt",
        R_ext=2.0,
        samples_per_cycle=2048,
    )
    omega = 2 * np.pi * 3.0
    ct = shunted_impedance(ROT.parameters, machine, 2.0, 1j * omega)
    assert_allclose(result.energy_per_cycle, math.pi * omega * 0.01**2 * ct.real, rtol=1e-5)


def test_loops_and_table_layout():
    result = dyno(EHA.parameters, 0.01, [1.0, 3.0])
    assert [set(row) for row in result.table()] == [
        {"frequency_hz", "peak_velocity", "peak_force", "energy_per_cycle"}
    ] * 2
    loop = result.loops[1]
    assert_allclose(loop["displacement"][0], loop["displacement"][-1], atol=1e-15)
    assert loop["force"].shape == loop["velocity"].shape


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"amplitude": 0.0}, "amplitude = 0.0 m"),
        ({"frequencies_hz": [1.0, -2.0]}, r"frequencies_hz\[1\] = -2.0 Hz"),
        ({"samples_per_cycle": 4}, "samples_per_cycle = 4"),
    ],
)
def test_bad_dyno_arguments(kwargs, match):
    arguments = {"amplitude": 0.01, "frequencies_hz": [1.0], **kwargs}
    with pytest.raises(InputError, match=match):
        dyno(ROT.parameters, **arguments)


def test_the_peak_force_and_energy_are_exact_by_default_over_random_devices():
    # Lightly damped, stiff devices whose compliance mode the sampled cycle
    # cannot resolve: the table is still the exact steady state, |c_t| X omega
    # and pi omega X^2 Re c_t (the network's closed form), to 1e-6.
    rng = np.random.default_rng(7)
    for _ in range(25):
        p = Parameters(
            m_eq=10 ** rng.uniform(-1, 2),
            c_eq=10 ** rng.uniform(0, 3),
            c_1=math.inf if rng.random() < 0.5 else 10 ** rng.uniform(3, 5),
            c_m=10 ** rng.uniform(-1, 1),
            k_m=10 ** rng.uniform(5, 9),
        )
        c_a = rng.uniform(0, 3000)
        result = dyno(p, 0.01, FREQUENCIES, c_a=c_a)
        omega = 2 * np.pi * np.array(FREQUENCIES)
        ct = evaluate(p, "c_t", 1j * omega, c_a)
        assert_allclose(result.peak_force, np.abs(ct) * 0.01 * omega, rtol=1e-6)
        assert_allclose(result.energy_per_cycle, np.pi * omega * 0.01**2 * ct.real, rtol=1e-6)


def test_the_loop_is_the_steady_state_in_phase():
    # F = -Re(c_t X omega e^{j omega t}) for x = X sin(omega t), sample by sample.
    p = EHA.parameters
    result = dyno(p, 0.01, [2.0], c_a=1000.0)
    loop = result.loops[0]
    omega = 2 * np.pi * 2.0
    ct = complex(evaluate(p, "c_t", 1j * omega, 1000.0))
    expected = -np.real(ct * 0.01 * omega * np.exp(1j * omega * loop["time"]))
    assert_allclose(loop["force"], expected, rtol=0, atol=1e-9 * abs(ct) * 0.01 * omega)
    assert_allclose(loop["velocity"], 0.01 * omega * np.cos(omega * loop["time"]), rtol=1e-12)
