"""Kept plants: reused for the same values, never for different ones."""

import math

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from emdamper import EHA, ROT, Parameters
from emdamper.machine import Machine
from emdamper.simulation import prepared, simulate
from emdamper.simulation.prepared import prepared_discrete, prepared_plant

MACHINE = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60)
T = np.arange(400) * 1e-3
V = 0.2 * np.sin(2 * np.pi * 4 * T) + 0.05 * np.sin(2 * np.pi * 37 * T)


@pytest.fixture(autouse=True)
def empty():
    prepared.clear()
    yield
    prepared.clear()


def _fresh(**kwargs):
    prepared.clear()
    return simulate(**kwargs)


def test_equal_values_share_one_plant_and_one_discretisation():
    a = prepared_plant(ROT.parameters, 100.0, "free-end", None, "ideal", True, None)
    copy = Parameters(
        **{k: float(getattr(ROT.parameters, k)) for k in ("m_eq", "c_eq", "c_1", "c_m", "k_m")}
    )
    assert copy is not ROT.parameters
    assert prepared_plant(copy, 100.0, "free-end", None, "ideal", True, None) is a
    assert prepared_discrete(a, 1e-3) is prepared_discrete(a, 1e-3)
    assert prepared_discrete(a, 1e-3) is not prepared_discrete(a, 2e-3)
    assert prepared_discrete(a, 1e-3) is not prepared_discrete(a, 1e-3, energy=False)
    assert prepared_discrete(a, 1e-3) is not prepared_discrete(a, 1e-3, integrals=False)
    assert prepared_discrete(a, 1e-3).integral is not None
    assert prepared_discrete(a, 1e-3, integrals=False).integral is None
    assert prepared_discrete(a, 1e-3, False, False, slice(0, 1)).G_u.shape[-1] == 1


@pytest.mark.parametrize(
    "change",
    [
        {"c_a": 250.0},
        {"closure": "machine"},
        {"params": EHA.parameters},
        {"params": Parameters(m_eq=5.0, c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=3e5)},
        {"machine": MACHINE, "mode": "current"},
        {"machine": MACHINE, "mode": "shunt", "R_ext": 0.5, "c_a": 0.0},
        {"machine": MACHINE, "mode": "shunt", "R_ext": 1.5, "c_a": 0.0},
    ],
)
def test_a_run_after_another_is_the_run_alone(change):
    # A kept plant must never answer for other values: each run after a
    # first one (which keeps its plant) equals the same run from empty.
    base = {"params": ROT.parameters, "time": T, "velocity": V, "c_a": 100.0}
    simulate(**base)
    simulate(**base, outputs=["F"], energy=False)
    kwargs = {**base, **change}
    for extra in ({}, {"outputs": ["F"], "energy": False}):
        after = simulate(**kwargs, **extra)
        alone = _fresh(**kwargs, **extra)
        assert_array_equal(after.signals["F"], alone.signals["F"])
        first = _fresh(**base, **extra)
        assert np.max(np.abs(after.signals["F"] - first.signals["F"])) > 0  # the change shows


def test_the_same_machine_in_another_mode_is_another_plant():
    base = {"params": ROT.parameters, "time": T, "velocity": V, "c_a": 100.0, "machine": MACHINE}
    simulate(**base, mode="current")
    after = simulate(**base, mode="ideal")
    assert_array_equal(after.signals["F"], _fresh(**base, mode="ideal").signals["F"])
    assert np.max(np.abs(after.signals["F"] - _fresh(**base, mode="current").signals["F"])) > 0


def test_a_step_after_another_is_the_step_alone():
    simulate(ROT.parameters, T, V, c_a=100.0)
    t2 = np.arange(400) * 2e-3
    after = simulate(ROT.parameters, t2, V, c_a=100.0)
    assert_array_equal(
        after.signals["F"],
        _fresh(params=ROT.parameters, time=t2, velocity=V, c_a=100.0).signals["F"],
    )


def test_large_families_are_not_kept_and_old_plants_are_dropped():
    big = Parameters(
        m_eq=np.linspace(1.0, 2.0, prepared.MAX_DEVICES + 1),
        c_eq=300.0,
        c_1=math.inf,
        c_m=50.0,
        k_m=3e5,
    )
    a = prepared_plant(big, 0.0, "free-end", None, "ideal", True, None)
    assert prepared_plant(big, 0.0, "free-end", None, "ideal", True, None) is not a
    first = prepared_plant(ROT.parameters, 0.0, "free-end", None, "ideal", True, None)
    for gain in range(1, prepared.MAX_PLANTS + 1):
        prepared_plant(ROT.parameters, float(gain), "free-end", None, "ideal", True, None)
    assert prepared_plant(ROT.parameters, 0.0, "free-end", None, "ideal", True, None) is not first


def test_bad_values_are_judged_by_the_builder():
    from emdamper.errors import InputError

    with pytest.raises(InputError, match="c_a"):
        prepared_plant(ROT.parameters, "fast", "free-end", None, "ideal", True, None)
    plant = prepared_plant(ROT.parameters, 0.0, "free-end", None, "ideal", True, None)
    with pytest.raises(InputError, match="dt"):
        prepared_discrete(plant, "1 ms")
