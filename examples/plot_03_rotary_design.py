"""
Build a device from its rotary hardware
=======================================

A motor drives a ball screw of 20 mm lead directly.
The rotating inertias and frictions reflect to the output shaft, then
through the screw's ratio ``tau = lead / 2 pi`` to the five lumped
parameters; the lead then sets the equivalent mass, which grows as
``1 / tau**2``.
"""

import matplotlib.pyplot as plt
import numpy as np

from emdamper import Parameters, RotaryDesign, Stage, features, reflect_stages, tau_from_ball_screw

motor = Stage(inertia=2e-4, friction=1e-4)  # [kg m^2], [N m s/rad]
screw = Stage(inertia=3e-5)
j_out, gamma_out = reflect_stages([motor, screw])
design = RotaryDesign(
    J_out=j_out,
    Gamma_out=gamma_out,
    tau=tau_from_ball_screw(0.02),
    c_1=float("inf"),
    c_m=50.0,
    k_m=2e5,
    m_linear=0.5,
)
print(design.parameters())

# %%
# The same hardware with other leads: a finer screw multiplies the equivalent
# mass and lowers the transmission resonance.

leads = np.linspace(0.005, 0.04, 50)  # [m/rev]
taus = leads / (2 * np.pi)
family = Parameters(
    m_eq=j_out / taus**2 + 0.5, c_eq=gamma_out / taus**2, c_1=np.inf, c_m=50.0, k_m=2e5
)
f = features(family)
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(leads * 1e3, f.resonance_frequency_hz)
ax.set(xlabel="screw lead [mm/rev]", ylabel="force resonance [Hz]")
ax2 = ax.twinx()
ax2.semilogy(leads * 1e3, family.m_eq, color="C1")
ax2.set_ylabel("m_eq [kg]", color="C1")
fig.tight_layout()
plt.show()
