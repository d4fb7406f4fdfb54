"""
The full car: two tracks, a turn, and a pothole under one side
==============================================================

A passenger car with an EHA at each corner under skyhook. First its
stationary ride on a class C road at 20 m/s when the left and right tracks
are identical, isotropic (Dodds and Robson's coherence) or independent:
as the tracks part, the body's heave falls (the two sides average out)
and its roll, with the seat's lateral acceleration, appears.
Then a time run that brakes in a steady left turn on that road, and one
over a pothole under the left wheels only.
"""

import matplotlib.pyplot as plt
import numpy as np

from emdamper import EHA
from emdamper.simulation.signals import Record
from emdamper.vehicle import (
    Law,
    braking,
    build_full_ride,
    combined,
    full_car,
    pothole,
    random_tracks,
    ride_metrics,
    simulate_ride,
    steady_cornering,
)

car = full_car("passenger-full")
model = build_full_ride(car, EHA.parameters, Law("skyhook", 1500.0), seat=(0.3, 0.4, 0.9))

for coherence in ("identical", "isotropic", "independent"):
    m = ride_metrics(model, "C", 20.0, coherence=coherence)
    print(
        f"{coherence:>11}: heave {m.body_acceleration_rms:.3f} m/s^2, "
        f"roll {m.other_rms['roll_acceleration']:.3f} rad/s^2, "
        f"seat Wd {m.other_rms['weighted_seat_lateral_acceleration']:.3f} m/s^2, "
        f"rear-right tyre load {m.other_rms['dynamic_tyre_load_rear_right']:.0f} N"
    )

# Braking at 4 m/s^2 from 3 s in a 0.5 g left turn, on isotropic tracks.
turn = combined(steady_cornering(0.5 * 9.81, 6.0, 1e-3), braking(4.0, 6.0, 1e-3, start=3.0))
left, right = random_tracks("C", 20.0, 6.0, 1e-3, car.track_f, "isotropic", seed=1)
run = simulate_ride(model, left, speed=20.0, right=right, manoeuvre=turn)

# A pothole 4 cm deep and 0.6 m long under the left wheels only.
hole = pothole(0.04, 0.6, 15.0, 2.0, 1e-3)
flat = Record(time=hole.time, velocity=np.zeros_like(hole.time))
bump_run = simulate_ride(model, hole, speed=15.0, right=flat)

fig, axes = plt.subplots(3, 1, figsize=(7, 7.5), sharex=False)
axes[0].plot(run.time, np.degrees(run.signals["roll_angle"]), label="roll")
axes[0].plot(run.time, np.degrees(run.signals["pitch_angle"]), "--", label="pitch")
axes[0].set(ylabel="angle [deg]", title="a braked turn on a class C road")
axes[0].legend()
axes[1].plot(run.time, run.signals["lateral_load_transfer_front"], label="lateral, front")
axes[1].plot(run.time, run.signals["lateral_load_transfer_rear"], "--", label="lateral, rear")
axes[1].plot(run.time, run.signals["longitudinal_load_transfer"], ":", label="to the front axle")
axes[1].set(xlabel="time [s]", ylabel="load transfer [N]")
axes[1].legend(fontsize="small")
for name, style, label in (
    ("dynamic_tyre_load", "-", "front left"),
    ("dynamic_tyre_load_front_right", "--", "front right"),
    ("dynamic_tyre_load_rear_left", "-.", "rear left"),
):
    axes[2].plot(bump_run.time, bump_run.signals[name], style, label=label)
axes[2].set(
    xlabel="time [s]", ylabel="dynamic tyre load [N]", title="a pothole under the left wheels"
)
axes[2].legend(fontsize="small")
fig.tight_layout()
plt.show()
