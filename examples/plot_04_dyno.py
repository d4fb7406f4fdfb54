"""
A dynamometer test and its loops
================================

The classic damper test: sinusoidal strokes of 20 mm at several
frequencies, with the machine imitating a 1.5 kN s/m damper. The
force-velocity loops open up as the absorber's inertia and compliance take
over: a damper of 1.5 kN s/m it is only at low frequency.
"""

import matplotlib.pyplot as plt

from emdamper import ROT
from emdamper.simulation import dyno

test = dyno(ROT.parameters, amplitude=0.02, frequencies_hz=[1, 2, 5, 10], c_a=1500.0)
for row in test.table():
    print({k: round(float(v), 4) for k, v in row.items()})

fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.8))
for f, loop in zip(test.frequency_hz, test.loops, strict=True):
    left.plot(loop["displacement"] * 1e3, loop["force"], label=f"{f:g} Hz")
    right.plot(loop["velocity"], loop["force"], label=f"{f:g} Hz")
left.set(xlabel="displacement [mm]", ylabel="force on the suspension F [N]")
right.set(xlabel="velocity [m/s]")
right.legend()
fig.tight_layout()
plt.show()
