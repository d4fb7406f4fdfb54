"""Physical properties every device, loop and run must have, over many devices.

Each is a law of the model rather than a number: stability of every valid
device, scaling, conjugate symmetry, the limits of stiff, light and leaky
devices, the loop area, time invariance and causality, and the energy
balance of a vehicle's time run.
"""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from emdamper import ROT, Parameters, evaluate, frequency_grid, state_space
from emdamper.simulation import dyno, simulate
from emdamper.vehicle import Law, build_ride, quarter_car, random_road, simulate_ride
from strategies import log_uniform, parameters

OMEGA = 2 * np.pi * np.logspace(-1, 4, 31)


def _scale(p, factor):
    return Parameters(**{k: v * factor for k, v in p.as_dict().items()})


@given(parameters(zero_damping=False), log_uniform(1e-3, 1e5))
def test_every_valid_device_and_its_machine_closure_are_stable(p, c_a):
    # A passive network: the open loop and the machine-speed law (extra
    # damping on the mass) have every pole in the open left half-plane.
    for poles in (state_space(p).poles(), state_space(p, c_a, "machine").poles()):
        assert np.all(poles.real < 0)


@given(parameters(zero_damping=False), log_uniform(1e-3, 1e3), log_uniform(0.0 + 1e-3, 1e4))
def test_scaling_every_parameter_scales_the_impedances_and_leaves_the_filter(p, factor, c_a):
    # H_a is a ratio of forces; H_v and c_t are impedances (N s/m): scaling
    # m_eq, c_eq, c_1, c_m, k_m (and c_a) by lambda scales them by lambda.
    scaled = _scale(p, factor)
    s = 1j * OMEGA
    assert_allclose(evaluate(scaled, "H_a", s), evaluate(p, "H_a", s), rtol=1e-10)
    assert_allclose(evaluate(scaled, "H_v", s), factor * evaluate(p, "H_v", s), rtol=1e-10)
    for closure in ("free-end", "machine"):
        assert_allclose(
            evaluate(scaled, "c_t", s, factor * c_a, closure),
            factor * evaluate(p, "c_t", s, c_a, closure),
            rtol=1e-10,
        )


@given(parameters(), st.sampled_from(["H_a", "H_v", "c_t"]))
def test_a_real_system_s_response_at_minus_j_omega_is_the_conjugate(p, quantity):
    s = 1j * OMEGA
    assert_allclose(
        evaluate(p, quantity, -s, 1500.0), np.conj(evaluate(p, quantity, s, 1500.0)), rtol=1e-12
    )


@given(parameters(zero_damping=False))
def test_a_rigid_transmission_is_the_limit_of_a_stiff_one(p):
    # k_m -> inf: the compliance vanishes; H_a -> c_1 / (c_1 + s m_eq + c_eq)
    # and H_v -> that times (s m_eq + c_eq), the mass branch and the leak in series.
    s = 1j * OMEGA[:10]
    stiff = Parameters(**{**p.as_dict(), "k_m": 1e14 * p.k_m})
    branch = s * p.m_eq + p.c_eq
    g = 1.0 / p.c_1
    assert_allclose(evaluate(stiff, "H_a", s), 1.0 / (1.0 + g * branch), rtol=1e-6)
    assert_allclose(evaluate(stiff, "H_v", s), branch / (1.0 + g * branch), rtol=1e-6)


@given(parameters(zero_damping=False))
def test_a_massless_device_is_the_limit_of_a_light_one(p):
    # m_eq -> 0: H_v is c_eq, c_1 and the compliance (k_m + s c_m)/s in series.
    s = 1j * OMEGA[:10]
    light = Parameters(**{**p.as_dict(), "m_eq": 1e-15 * p.m_eq})
    series = 1.0 / (1.0 / p.c_eq + 1.0 / p.c_1 + s / (p.k_m + s * p.c_m))
    assert_allclose(evaluate(light, "H_v", s), series, rtol=1e-6)


@given(parameters(rigid=False, zero_damping=False))
def test_a_leak_without_resistance_transmits_nothing(p):
    # c_1 -> 0: the bypass short-circuits the machine; no force reaches the end.
    s = 1j * OMEGA[:10]
    leaky = Parameters(**{**p.as_dict(), "c_1": 1e-12})
    reference = evaluate(p, "H_v", s)
    assert np.all(np.abs(evaluate(leaky, "H_v", s)) < 1e-9 * np.abs(reference))
    assert np.all(np.abs(evaluate(leaky, "H_a", s)) < 1e-9)


@given(parameters(zero_damping=False), log_uniform(0.3, 30.0), st.floats(0.0, 3000.0))
def test_the_force_displacement_loop_s_area_is_the_energy_per_cycle(p, frequency, c_a):
    # The energy the suspension puts in over a cycle is the area of the
    # loop, -closed integral of F dx (trapezoids over the sampled cycle).
    result = dyno(p, 0.01, [frequency], c_a=c_a, samples_per_cycle=4096)
    loop = result.loops[0]
    area = -np.trapezoid(loop["force"], loop["displacement"])
    scale = np.pi * 0.01 * result.peak_force[0]  # the largest area a loop of that peak can have
    assert abs(area - result.energy_per_cycle[0]) <= 1e-5 * scale


def test_the_simulation_is_time_invariant_and_causal():
    dt = 1e-4
    t = np.arange(4000) * dt
    rng = np.random.default_rng(3)
    velocity = np.convolve(rng.standard_normal(t.size), np.ones(20) / 20, mode="same")
    velocity[:500] = 0.0  # at rest before the input starts
    force = simulate(ROT.parameters, t, velocity=velocity, c_a=800.0).signals["F"]
    # Time invariance: the input delayed by k samples gives the output delayed by k.
    k = 300
    delayed = np.concatenate([np.zeros(k), velocity[:-k]])
    later = simulate(ROT.parameters, t, velocity=delayed, c_a=800.0).signals["F"]
    assert_allclose(later[k:], force[:-k], rtol=0, atol=1e-12 * np.max(np.abs(force)))
    # Causality: changing the input after a sample changes nothing before it
    # (the first-order hold reaches one sample back, to the line's start).
    cut = 2500
    changed = velocity.copy()
    changed[cut:] += 0.5
    other = simulate(ROT.parameters, t, velocity=changed, c_a=800.0).signals["F"]
    assert np.array_equal(other[: cut - 1], force[: cut - 1])
    assert not np.allclose(other[cut + 1 :], force[cut + 1 :])


def test_the_geometric_frequency_grid():
    f = frequency_grid(0.1, 1000.0, 41)
    assert f[0] == 0.1
    assert f[-1] == 1000.0
    ratios = f[1:] / f[:-1]
    assert_allclose(ratios, 10 ** (4 / 40), rtol=1e-12)


def test_a_vehicle_run_s_energy_balances():
    # Over a long run the power the road puts into the car (the dynamic load
    # times the road's speed) goes into the dampers and the machine; what
    # remains is the change in stored energy, bounded, so the means agree to
    # about E_stored / (P T).
    model = build_ride(quarter_car("matlab"), ROT.parameters, Law("skyhook", 2000.0))
    road = random_road("C", 20.0, 300.0, 1e-3, seed=4, n_band=(0.011, 2.0))
    run = simulate_ride(model, road)
    into = run.signals["dynamic_tyre_load"] * run.signals["road_velocity"]
    out = sum(run.power[name] for name in model.forms) + run.power["harvest"]
    assert math.isclose(np.mean(into), np.mean(out), rel_tol=5e-3)
    # And not by accident: the harvest alone does not balance it.
    assert not math.isclose(np.mean(into), np.mean(run.power["harvest"]), rel_tol=0.1)
