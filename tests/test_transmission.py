import math

import pytest
from numpy.testing import assert_allclose

from emdamper import (
    InputError,
    Parameters,
    RotaryDesign,
    Stage,
    reflect_stages,
    tau_from_ball_screw,
    tau_from_lever,
    tau_from_modelica_ratio,
    tau_from_pump,
    tau_from_simscape_lead,
    tau_to_modelica_ratio,
    tau_to_simscape_lead,
)
from tolerances import ALGEBRAIC


def test_ball_screw_pump_and_lever():
    assert_allclose(tau_from_ball_screw(0.02), 0.02 / (2 * math.pi), **ALGEBRAIC)
    # 10 cm^3/rev into a 10 cm^2 piston: 1 cm of stroke per revolution.
    assert_allclose(tau_from_pump(1e-5, 1e-3), 0.01 / (2 * math.pi), **ALGEBRAIC)
    assert tau_from_lever(0.15) == 0.15


def test_converters_are_inverse_pairs():
    tau = 0.004
    assert_allclose(tau_to_modelica_ratio(tau), 250.0, **ALGEBRAIC)
    assert_allclose(tau_from_modelica_ratio(tau_to_modelica_ratio(tau)), tau, **ALGEBRAIC)
    assert_allclose(tau_to_simscape_lead(tau), 2 * math.pi * tau, **ALGEBRAIC)
    assert_allclose(tau_from_simscape_lead(tau_to_simscape_lead(tau)), tau, **ALGEBRAIC)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: tau_from_ball_screw(0.0), "lead"),
        (lambda: tau_from_pump(-1.0, 1.0), "displacement"),
        (lambda: tau_from_pump(1.0, math.nan), "piston_area"),
        (lambda: tau_from_lever(math.inf), "lever_arm"),
        (lambda: tau_to_modelica_ratio(0.0), "tau"),
        (lambda: tau_from_modelica_ratio(-1.0), "ratio"),
        (lambda: Stage(inertia=-1.0), "inertia"),
        (lambda: Stage(inertia=1.0, speed_ratio=0.0), "speed_ratio"),
        (lambda: reflect_stages([]), "stages"),
        (lambda: RotaryDesign(J_out=1.0, Gamma_out=0.0, tau=0.0, c_1=1.0, c_m=0.0, k_m=1.0), "tau"),
        (lambda: RotaryDesign(J_out=1.0, Gamma_out=0.0, tau=1.0, c_1=1.0, c_m=0.0, k_m=0.0), "k_m"),
    ],
)
def test_bad_inputs_name_the_parameter(call, name):
    with pytest.raises(InputError, match=rf"^{name} = "):
        call()


def test_reflection_preserves_kinetic_energy():
    # A motor at 9x the output speed (two planetary stages of 3) and a rocker.
    stages = [
        Stage(inertia=2e-4, friction=1e-4, speed_ratio=9.0),
        Stage(inertia=3e-3, friction=0.01, speed_ratio=3.0),
        Stage(inertia=0.02),
    ]
    j_out, gamma_out = reflect_stages(stages)
    omega_out = 7.0
    kinetic = sum(0.5 * s.inertia * (s.speed_ratio * omega_out) ** 2 for s in stages)
    dissipated = sum(s.friction * (s.speed_ratio * omega_out) ** 2 for s in stages)
    assert_allclose(0.5 * j_out * omega_out**2, kinetic, **ALGEBRAIC)
    assert_allclose(gamma_out * omega_out**2, dissipated, **ALGEBRAIC)


def test_rotary_reduction_adds_linear_mass_and_damping():
    tau = tau_from_ball_screw(0.01)
    design = RotaryDesign(
        J_out=1e-3, Gamma_out=2e-3, tau=tau, c_1=1e4, c_m=10.0, k_m=1e6, m_linear=0.7, c_linear=30.0
    )
    expected = Parameters(
        m_eq=1e-3 / tau**2 + 0.7, c_eq=2e-3 / tau**2 + 30.0, c_1=1e4, c_m=10.0, k_m=1e6
    )
    assert design.parameters() == expected
    # Energy check independent of the formula: 1/2 J w^2 = 1/2 (m_eq - m_lin) v^2 with v = tau w.
    omega = 3.0
    assert_allclose(
        0.5 * 1e-3 * omega**2,
        0.5 * (design.parameters().m_eq - 0.7) * (tau * omega) ** 2,
        **ALGEBRAIC,
    )


@pytest.mark.parametrize("tau", [1e-200, 1e-160])
def test_a_transmission_whose_square_underflows_or_overflows_the_reduction_is_refused(tau):
    # tau^2 = 0 divided by zero; 1e-3 / 1e-320 is inf: both gave tracebacks.
    with pytest.raises(InputError) as refused:
        RotaryDesign(J_out=1e-3, Gamma_out=1e-4, tau=tau, c_1=math.inf, c_m=50.0, k_m=2e5)
    assert str(refused.value) == (
        f"tau = {tau!r} m/rad is not allowed: J_out / tau^2 and Gamma_out / tau^2 overflow a "
        "float (tau^2 underflows); tau must be far larger"
    )
    # A small but honest ratio still reduces exactly.
    design = RotaryDesign(J_out=1e-3, Gamma_out=1e-4, tau=1e-6, c_1=math.inf, c_m=50.0, k_m=2e5)
    assert design.parameters().m_eq == 1e-3 / 1e-12
