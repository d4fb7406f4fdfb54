"""The energy summary's signs and ratios, each against its definition written out by hand."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import ROT
from emdamper.machine import Machine
from emdamper.simulation import simulate

MACHINE = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60, bandwidth_hz=2000.0)
F_HZ, DT = 8.0, 2e-5
T = np.arange(0.0, 2.0 + DT / 2, DT)
V = 0.1 * np.cos(2 * np.pi * F_HZ * T)


def test_a_braking_ideal_machine_harvests_what_it_takes():
    # F_a = -c_a v: the machine's power F_a v_eq is negative on average, and
    # what it harvests is exactly its energy with the sign turned.
    summary = simulate(ROT.parameters, T, velocity=V, c_a=1500.0).summary()
    assert summary["energy_machine"] < 0
    assert summary["energy_harvested"] == -summary["energy_machine"]


def test_a_shunt_harvests_its_share_of_the_electromotive_energy():
    R_ext = 1.5
    run = simulate(ROT.parameters, T, velocity=V, machine=MACHINE, mode="shunt", R_ext=R_ext)
    summary = run.summary()
    # The same current flows through R and R_ext: R_ext takes R_ext/(R + R_ext)
    # of the electrical energy, up to what the inductance holds at the end.
    held = 0.5 * MACHINE.L * run.signals["current"][-1] ** 2
    taken = -summary["energy_machine"]  # the mechanical energy the machine converted
    assert summary["energy_harvested"] == run.energy["harvested"][-1]
    assert summary["efficiency"] == pytest.approx(summary["energy_harvested"] / taken, rel=1e-12)
    share = R_ext / (MACHINE.R + R_ext)
    assert abs(summary["energy_harvested"] - share * taken) <= share * held * (1 + 1e-9)


def test_a_motoring_machine_s_efficiency_is_mechanical_out_over_electrical_in():
    # The free end held still, the current loop drives the mass with a force
    # command: all the machine's mechanical energy comes from the supply.
    command = 40.0 * np.sin(2 * np.pi * F_HZ * T)
    run = simulate(
        ROT.parameters,
        T,
        velocity=np.zeros_like(T),
        actuator_force=command,
        machine=MACHINE,
        mode="current",
    )
    summary = run.summary()
    mechanical, electrical = summary["energy_machine"], summary["energy_supply"]
    assert mechanical > 0
    assert electrical > mechanical
    assert summary["efficiency"] == pytest.approx(mechanical / electrical, rel=1e-12)
    # What the supply gave and the mechanics did not get went into the copper
    # (and the winding's magnetic energy).
    stored = 0.5 * MACHINE.L * run.signals["current"][-1] ** 2
    assert_allclose(electrical - mechanical, summary["energy_copper"] + stored, rtol=1e-6)


def test_a_harvesting_current_loop_s_efficiency_is_electrical_out_over_mechanical_in():
    run = simulate(ROT.parameters, T, velocity=V, c_a=2000.0, machine=MACHINE, mode="current")
    summary = run.summary()
    returned, taken = -summary["energy_supply"], -summary["energy_machine"]
    assert returned > 0
    assert taken > returned
    assert summary["efficiency"] == pytest.approx(returned / taken, rel=1e-12)
    assert summary["energy_copper"] > 0
