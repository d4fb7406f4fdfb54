"""A feedback law's row, and how an element's command enters the loop.

The reference for ``Commands`` is the builder itself: a loop built with a
feedback law ``u = r . x`` must equal the loop built with no law plus
``B u`` in the equations and ``D u`` in every output.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import EHA, ROT, InputError, Parameters
from emdamper.machine import Machine
from emdamper.vehicle import build_half_ride, build_ride, half_car, quarter_car
from emdamper.vehicle.loop import Law

QUARTER = quarter_car("passenger")
HALF = half_car("passenger-half")


def _models(kind: str, law: Law | None = None):
    if kind == "quarter-absorber":
        return build_ride(QUARTER, ROT.parameters, law, mode="ideal")
    if kind == "quarter-ideal":
        return build_ride(QUARTER, "ideal", law)
    if kind == "half-mixed":
        return build_half_ride(HALF, EHA.parameters, "ideal", law)
    raise AssertionError(kind)


@pytest.mark.parametrize("kind", ["quarter-absorber", "quarter-ideal", "half-mixed"])
def test_a_feedback_law_is_the_open_loop_plus_its_commands(kind):
    rng = np.random.default_rng(7)
    base = _models(kind)
    n = base.A.shape[-1]
    assert len(base.state_names) == n and len(set(base.state_names)) == n
    commands = base.commands
    assert commands is not None and commands.B.shape == (n, len(commands.names))
    # A random row per commanded corner (the half car's law is shared here).
    row = rng.normal(size=n) * 1e3
    closed = _models(kind, Law("feedback", row=row))
    u = np.outer(np.ones(len(commands.names)), row)  # every corner asks row . x
    assert_allclose(closed.A, base.A + commands.B @ u, rtol=1e-12, atol=1e-9)
    for name, (C, D) in base.outputs.items():
        C_closed, D_closed = closed.outputs[name]
        assert_allclose(C_closed, C + commands.outputs[name] @ u, rtol=1e-12, atol=1e-9)
        assert_allclose(D_closed, D, rtol=0, atol=0)


def test_a_feedback_row_equal_to_a_hand_set_law_builds_the_same_loop():
    viscous = build_ride(QUARTER, ROT.parameters, Law("viscous", 3000.0))
    n = viscous.A.shape[-1]
    v = np.zeros(n)
    v[1], v[3] = 1.0, -1.0  # body speed minus wheel speed
    feedback = build_ride(QUARTER, ROT.parameters, Law("feedback", row=-3000.0 * v))
    assert_allclose(feedback.A, viscous.A, rtol=0, atol=0)
    machine = build_ride(QUARTER, ROT.parameters, Law("viscous", 3000.0, closure="machine"))
    on_v_eq = np.zeros(n)
    on_v_eq[machine.state_names.index("absorber_v_eq")] = -3000.0
    assert_allclose(
        build_ride(QUARTER, ROT.parameters, Law("feedback", row=on_v_eq)).A, machine.A, atol=0
    )


def test_commands_of_an_ideal_actuator_and_of_an_absorber():
    # An ideal force acts on body and wheel (1/m_s up, 1/m_u down); an
    # absorber's command acts on its own m_eq only (1/m_eq on v_eq).
    ideal = build_ride(QUARTER, "ideal").commands
    assert_allclose(ideal.B[:, 0], [0.0, 1 / QUARTER.m_s, 0.0, -1 / QUARTER.m_u], rtol=1e-15)
    assert ideal.outputs["absorber_force"][0] == 1.0
    absorber = build_ride(QUARTER, ROT.parameters)
    column = absorber.commands.B[:, 0]
    v_eq = absorber.state_names.index("absorber_v_eq")
    assert_allclose(column[v_eq], 1 / ROT.parameters.m_eq, rtol=1e-15)
    assert np.count_nonzero(column) == 1
    assert absorber.commands.outputs["absorber_force"][0] == 0.0
    assert absorber.commands.outputs["actuator_force"][0] == 1.0
    # Nothing to command: no element, a shunt, a sweep.
    assert build_ride(QUARTER, None).commands is None
    machine = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60, bandwidth_hz=2000.0)
    shunted = build_ride(QUARTER, ROT.parameters, machine=machine, mode="shunt", R_ext=2.0)
    assert shunted.commands is None
    family = Parameters(m_eq=[2.0, 5.6], c_eq=300.0, c_1=np.inf, c_m=50.0, k_m=2e5)
    assert build_ride(QUARTER, family).commands is None


def test_a_feedback_law_is_refused_where_it_cannot_mean_anything():
    with pytest.raises(InputError, match="a feedback law takes a row over the state"):
        Law("feedback")
    with pytest.raises(InputError, match="only a feedback law does"):
        Law("skyhook", 100.0, row=(1.0, 2.0))
    with pytest.raises(InputError, match="must be finite numbers"):
        Law("feedback", row=(1.0, np.nan))
    with pytest.raises(InputError, match="this model has 6 states"):
        build_ride(QUARTER, ROT.parameters, Law("feedback", row=(1.0, 2.0)))
    with pytest.raises(InputError, match="needs a force element"):
        build_ride(QUARTER, None, Law("feedback", row=np.zeros(4)))
