"""
The paper's figures: H_a, F/v and c_t of the two prototypes
============================================================

The four figures that present the generalized model in *A Generalized Model
to Describe Electromagnetic Shock Absorbers*: the force filter ``H_a`` and
the impedance ``F/v = -H_v`` of the electro-hydrostatic (EHA) and the
electro-mechanical rotary (ROT) prototypes, then each one's closed-loop
impedance ``c_t`` for damping gains ``c_a`` from 0 to 3 kN s/m.
"""

import matplotlib.pyplot as plt
import numpy as np

from emdamper import EHA, ROT, response

f = np.logspace(-1, 3, 600)  # [Hz]
fig, axes = plt.subplots(2, 2, figsize=(9, 6), sharex=True)
for device in (EHA, ROT):
    for column, quantity in enumerate(("H_a", "F/v")):
        r = response(device.parameters, quantity, f)
        axes[0, column].loglog(f, r.magnitude, label=device.name)
        axes[1, column].semilogx(f, r.phase_deg, label=device.name)
axes[0, 0].set(title="H_a: force filter", ylabel="magnitude [N/N]")
axes[0, 1].set(title="F/v = -H_v: impedance", ylabel="magnitude [N s/m]")
for ax in axes[1]:
    ax.set(xlabel="frequency [Hz]", ylabel="phase [deg]")
axes[0, 0].legend()
fig.tight_layout()

# %%
# The closed loop: ``c_t = -F/v`` with the law ``F_a = -c_a v``. The EHA's
# large equivalent mass (100 kg) makes it an inerter above a few hertz
# whatever the gain; the ROT keeps the commanded damping up to its
# transmission resonance near 30 Hz.

fig, axes = plt.subplots(1, 2, figsize=(9, 3.5), sharey=True)
for ax, device in zip(axes, (EHA, ROT), strict=True):
    for c_a in np.arange(0.0, 3001.0, 1000.0):
        r = response(device.parameters, "c_t", f, c_a=c_a)
        ax.loglog(f, r.magnitude, label=f"c_a = {c_a:.0f} N s/m")
    ax.set(title=f"c_t of the {device.name}", xlabel="frequency [Hz]")
axes[0].set_ylabel("|c_t| [N s/m]")
axes[1].legend(fontsize="small")
fig.tight_layout()
plt.show()

# %%
# Table 2 of the paper: the dynamic features of both prototypes, computed at
# exact stationary points (no frequency grid). ``emdamper report`` prints the
# published values beside these.

from emdamper import compare

print(compare([EHA, ROT]).render("table"))
