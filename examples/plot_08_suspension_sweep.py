"""
A suspension sweep in one call
==============================

Every combination of 31 passive dampings and 21 skyhook gains around the
ROT (651 designs), solved in one compiled pass: comfort against suspension
travel, and the design that is best for comfort within 20 mm of travel.
"""

import matplotlib.pyplot as plt
import numpy as np

from emdamper import ROT
from emdamper.vehicle import Law, QuarterCar, build_ride, ride_metrics

c_s = np.linspace(0.0, 3000.0, 31)  # [N s/m]
cars = QuarterCar(m_s=300.0, m_u=60.0, k_s=16e3, k_t=190e3, c_s=c_s)
gains = np.geomspace(100.0, 1e4, 21)  # [N s/m]
comfort = np.empty((31, 21))
travel = np.empty((31, 21))
for j, c_a in enumerate(gains):  # one batch of 31 cars per gain
    m = ride_metrics(build_ride(cars, ROT.parameters, Law("skyhook", c_a)), "C", speed=20.0)
    comfort[:, j] = m.weighted_body_acceleration_rms
    travel[:, j] = m.suspension_deflection_rms

ok = travel <= 0.02
best = np.unravel_index(np.nanargmin(np.where(ok, comfort, np.nan)), comfort.shape)
print(f"best within 20 mm: c_s = {c_s[best[0]]:.0f} N s/m, c_a = {gains[best[1]]:.0f} N s/m")

fig, ax = plt.subplots(figsize=(6.5, 4))
points = ax.scatter(1e3 * travel, comfort, c=np.log10(gains)[None, :].repeat(31, 0), s=8)
ax.axvline(20.0, color="grey", ls=":")
ax.plot(1e3 * travel[best], comfort[best], "r*", ms=14, label="best within 20 mm")
ax.set(xlabel="suspension deflection RMS [mm]", ylabel="Wk-weighted RMS [m/s^2]")
fig.colorbar(points, label="log10 c_a [N s/m]")
ax.legend()
fig.tight_layout()
plt.show()
