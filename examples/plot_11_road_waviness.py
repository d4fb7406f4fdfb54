"""
Roads of any waviness, exactly
==============================

ISO 8608 gives each road class a waviness ``w = 2`` by default, but measured
roads range from about 1.5 to 3.5: below 2 the road speed has more energy at
high frequency, above 2 at low frequency. For ``w = 2`` the stationary
metrics come from a Lyapunov equation over all frequencies; for any other
``w`` the quarter car takes the modal route, exact over the road's band
(0.011 to 2.83 cycles/m, 0.22 to 57 Hz at 20 m/s). Here the ROT under a
skyhook law and a passive damper of the same car, on class C at 20 m/s,
for waviness from 1.5 to 3.5, every point by the modal route (``w = 2``
too, so that all of them cover the same band; the Lyapunov route adds what
lies outside it, for the ROT's travel about 2 %): comfort improves and
travel grows as the road's energy moves down the spectrum.
"""

import matplotlib.pyplot as plt
import numpy as np

from emdamper import ROT
from emdamper.vehicle import Law, QuarterCar, build_ride, ride_metrics

car = QuarterCar(m_s=300.0, m_u=60.0, k_s=16e3, k_t=190e3, c_s=300.0)
loops = {
    "ROT, skyhook 2000 N s/m": build_ride(car, ROT.parameters, Law("skyhook", 2000.0)),
    "passive damper 1500 N s/m": build_ride(
        QuarterCar(m_s=300.0, m_u=60.0, k_s=16e3, k_t=190e3, c_s=1500.0), None
    ),
}
waviness = np.linspace(1.5, 3.5, 21)
fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(6.5, 5.5))
for label, model in loops.items():
    runs = [ride_metrics(model, "C", 20.0, w=w, method="modal") for w in waviness]
    top.plot(waviness, [r.weighted_body_acceleration_rms for r in runs], label=label)
    bottom.plot(waviness, [1e3 * r.suspension_deflection_rms for r in runs], label=label)
    everywhere = ride_metrics(model, "C", 20.0)  # w = 2, all frequencies
    in_band = runs[5]  # w = 2 on the band
    print(
        f"{label}: travel at w = 2 {1e3 * in_band.suspension_deflection_rms:.2f} mm on the band, "
        f"{1e3 * everywhere.suspension_deflection_rms:.2f} mm over all frequencies"
    )
for ax in (top, bottom):
    ax.axvline(2.0, color="grey", ls=":")
top.set(ylabel="Wk-weighted RMS [m/s^2]", title="Class C at 20 m/s")
bottom.set(xlabel="waviness w [-]", ylabel="suspension deflection RMS [mm]")
top.legend()
fig.tight_layout()
plt.show()
