"""
The machine's electrical constants
==================================

A second stage after the mechanical fit: records of the driven ROT with its
current and terminal voltage give the force constant, the winding's
resistance and inductance, and the EMF constant.
"""

import matplotlib.pyplot as plt

from emdamper import ROT
from emdamper.identification import fit_electrical, synthesize_electrical
from emdamper.machine import Machine
from emdamper.simulation import band_limited_noise

machine = Machine(k_t=0.5, k_e=0.5, R=0.8, L=2e-3, tau_m=0.01, bandwidth_hz=200.0)
motion = band_limited_noise(0.1, 0.5, 100.0, 2.0, 1e-4, seed=1)
command = 200.0 * band_limited_noise(1.0, 0.5, 100.0, 2.0, 1e-4, seed=2).velocity  # [N]
record = synthesize_electrical(ROT.parameters, machine, motion, command, noise=0.01, seed=0)
result = fit_electrical(record, ROT.parameters, tau_m=machine.tau_m)
units = result.units()
for name, value in result.values.items():
    low, high = result.confidence_95[name]
    print(f"{name:4s} {value:.6g} {units[name]}  (95 %: {low:.6g} to {high:.6g})")

fig, ax = plt.subplots(figsize=(7, 3.5))
ax.plot(record.time[:2000], record.current[:2000], lw=0.8)
ax.set(xlabel="time [s]", ylabel="current [A]", title="the measured current (first 0.2 s)")
fig.tight_layout()
plt.show()
