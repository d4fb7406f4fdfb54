"""
A half car on a random road, in time
====================================

Bounce and pitch with an absorber at each axle: 20 s of a class C road at
25 m/s, the rear wheel meeting the front wheel's road ``(a + b)/V`` later.
"""

import matplotlib.pyplot as plt

from emdamper import ROT
from emdamper.vehicle import Law, build_half_ride, half_car, random_road, simulate_ride

car = half_car("passenger-half")
model = build_half_ride(car, ROT.parameters, ROT.parameters, Law("skyhook", 1500.0))
road = random_road("C", 25.0, 20.0, 1e-3, seed=3)
run = simulate_ride(model, road, speed=25.0)
rms = run.rms(settle=2.0)  # each signal's RMS after 2 s [its unit]
print({k: round(v, 4) for k, v in rms.items() if not k.startswith("mean_")})

fig, axes = plt.subplots(3, 1, figsize=(7, 6.5), sharex=True)
axes[0].plot(run.time, run.signals["body_acceleration"])
axes[0].set(ylabel="body [m/s^2]")
axes[1].plot(run.time, 1e3 * run.signals["suspension_deflection"], label="front")
axes[1].plot(run.time, 1e3 * run.signals["suspension_deflection_rear"], label="rear")
axes[1].set(ylabel="suspension [mm]")
axes[1].legend()
axes[2].plot(run.time, run.signals["actuator_force"], label="front")
axes[2].plot(run.time, run.signals["actuator_force_rear"], label="rear")
axes[2].set(xlabel="time [s]", ylabel="machine force [N]")
fig.tight_layout()
plt.show()
