"""
Output feedback from real sensors: LQG and H-infinity through the absorber
==========================================================================

A car does not measure its state. Here the controller reads the body's
accelerometer and the suspension's ride-height sensor (a MEMS accelerometer
of 1 mm/s^2/sqrt(Hz), a sensor of 10 um/sqrt(Hz)), and each design is made
twice: on an ideal force between body and wheel, and on the EHA itself.
Every design then runs on the EHA in a passenger quarter car on an ISO 8608
class C road at 20 m/s.

Both output-feedback designs made for an ideal force destabilise the car
through the EHA: the LQG a mode near 150 Hz (the absorber's compliance),
the H-infinity design one near 14 Hz. Designed on the EHA, both are stable.
The LQG keeps the mean ride close to the full-state LQR's, but its disk
margin (the gain and phase change it tolerates at once) is tiny: Doyle's
"there are none" of 1978. The H-infinity design bounds the worst case
instead, at the price of far more force.
"""

import math

import matplotlib.pyplot as plt
import numpy as np

from emdamper import EHA
from emdamper.control import (
    DEFAULT_WEIGHTS,
    closed_loop,
    generalized_plant,
    lqg,
    lqr,
    stability_margins,
)
from emdamper.control.hinf import hinf
from emdamper.vehicle import quarter_car, ride_metrics, transmissibility

car = quarter_car("passenger")
sensors = ("body_acceleration", "suspension_deflection")
noise = {"body_acceleration": 1e-3, "suspension_deflection": 1e-5}  # per sqrt(Hz)

designs = {}
for model in ("ideal", "absorber"):
    plant = generalized_plant(car, EHA, model)
    designs[f"LQR on {model}"] = lqr(plant, DEFAULT_WEIGHTS)
    designs[f"LQG on {model}"] = lqg(plant, DEFAULT_WEIGHTS, sensors, noise)
    designs[f"H-inf on {model}"] = hinf(plant, DEFAULT_WEIGHTS, sensors, noise)

print(f"{'design':<18} {'on the EHA':<22} {'Wk RMS [m/s^2]':>15} {'force [N]':>10} {'disk':>7}")
loops = {}
for name, controller in designs.items():
    loop = closed_loop(controller, car, EHA, label=name)
    if loop.stable():
        loops[name] = loop
        ride = ride_metrics(loop, "C", 20.0)
        disk = stability_margins(controller, car, EHA).disk_margin[0]
        print(
            f"{name:<18} {'stable':<22} {ride.weighted_body_acceleration_rms:>15.3f} "
            f"{ride.actuator_force_rms:>10.0f} {disk:>7.3f}"
        )
    else:
        mode = max(loop.unstable_modes(), key=lambda m: m["growth_rate"])
        print(f"{name:<18} unstable at {mode['frequency_hz']:.0f} Hz")

f = np.geomspace(0.3, 50.0, 600)
fig, ax = plt.subplots(figsize=(6.5, 4.2), layout="constrained")
for (name, loop), style in zip(loops.items(), ("-", "--", ":", "-."), strict=False):
    ax.loglog(f, np.abs(transmissibility(loop, "body_acceleration", f)), style, label=name)
ax.set(
    xlabel="frequency [Hz]",
    ylabel="body acceleration / road displacement [1/s^2]",
    title="The designs that stay stable on the EHA (passenger quarter car)",
)
ax.grid(True, which="both", alpha=0.4)
ax.legend(fontsize="small")
plt.show()

# %%
# Why the LQG's margin is small
# -----------------------------
#
# The return ratio at the actuator input, ``L(s) = -K(s) G(s)``, of the LQR
# stays outside the unit circle around -1 (Kalman's guarantee). The LQG's
# starts next to -1 at the lowest frequencies: there ``1 + L`` nearly
# vanishes, the loop's slow mode (about -0.01 1/s), and a change of gain of
# a fraction of a percent would make it unstable.

from emdamper.control.margins import return_ratio

omega = 2 * math.pi * np.geomspace(0.01, 200.0, 4000)
fig, ax = plt.subplots(figsize=(5.5, 5.0), layout="constrained")
for name in ("LQR on absorber", "LQG on absorber"):
    L = return_ratio(designs[name], car, EHA, 1j * omega)[:, 0, 0]
    ax.plot(L.real, L.imag, label=name)
ax.plot([-1], [0], "k+", ms=12)
ax.add_patch(plt.Circle((-1, 0), 1.0, fill=False, ls=":", color="grey"))
ax.set(xlim=(-3, 2), ylim=(-2.5, 2.5), xlabel="Re L", ylabel="Im L", aspect="equal")
ax.set_title("Return ratios on the EHA (0.01 to 200 Hz)")
ax.legend(fontsize="small")
plt.show()
