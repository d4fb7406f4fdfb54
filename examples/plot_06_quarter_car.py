"""
The absorber in a quarter car on an ISO 8608 road
=================================================

The same skyhook law applied by an ideal actuator, by the ROT and by the
EHA, on a class C road at 20 m/s: stationary metrics (exact, from a
Lyapunov equation) and the body's transmissibility.
"""

import matplotlib.pyplot as plt
import numpy as np

from emdamper import EHA, ROT
from emdamper.vehicle import Law, build_ride, quarter_car, ride_metrics, transmissibility

car, law = quarter_car("matlab"), Law("skyhook", 2000.0)
elements = {"ideal actuator": "ideal", "ROT": ROT.parameters, "EHA": EHA.parameters}
f = np.logspace(-1, 2, 400)  # [Hz]
fig, ax = plt.subplots(figsize=(7, 4))
for name, element in elements.items():
    model = build_ride(car, element, law)
    m = ride_metrics(model, "C", speed=20.0)
    print(
        f"{name:15s} Wk RMS {m.weighted_body_acceleration_rms:.3f} m/s^2 ({m.comfort}), "
        f"suspension {1e3 * m.suspension_deflection_rms:.1f} mm, "
        f"tyre load ratio {m.dynamic_load_ratio:.3f}"
    )
    ax.loglog(f, np.abs(transmissibility(model, "body_acceleration", f)), label=name)
ax.set(
    xlabel="frequency [Hz]",
    ylabel="body acceleration per road displacement [1/s^2]",
    title="skyhook, c_a = 2 kN s/m",
)
ax.legend()
fig.tight_layout()
plt.show()
