"""
A time run with limits, and the energy balance
==============================================

The ROT driven by a 5 Hz stroke, its machine limited to 300 N and 200 W and
with 20 N of Coulomb friction. The run returns every power term; their
energies balance against the stored energy to rounding.
"""

import matplotlib.pyplot as plt

from emdamper import ROT
from emdamper.simulation import Limits, simulate, sine

record = sine(amplitude=0.02, frequency_hz=5.0, duration=1.0, dt=1e-4)
free = simulate(ROT.parameters, record.time, velocity=record.velocity, c_a=1500.0)
limited = simulate(
    ROT.parameters,
    record.time,
    velocity=record.velocity,
    c_a=1500.0,
    limits=Limits(force=300.0, power=200.0, coulomb=20.0),
)
print("balance residual, limited run:", limited.summary()["balance_residual"])

fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
top.plot(free.time, free.signals["F_a"], label="no limits")
top.plot(limited.time, limited.signals["F_a"], label="300 N, 200 W, friction")
top.set(ylabel="machine force F_a [N]")
top.legend()
for name, energy in limited.energy.items():
    bottom.plot(limited.time, energy, label=name)
bottom.set(xlabel="time [s]", ylabel="energy [J]")
bottom.legend(fontsize="small", ncol=2)
fig.tight_layout()
plt.show()
