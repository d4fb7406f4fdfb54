"""
Designing a controller through the absorber
===========================================

Most active-suspension designs assume an ideal force between body and wheel.
The EHA puts its inertance, compliance and leakage there instead: its
resonance (2.6 Hz) sits between the body and wheel modes. Here one LQR,
with the same weights, is designed three times — on an ideal force, on a
force behind a 10 Hz lag, and on the EHA itself — and every design runs on
the EHA in a passenger quarter car on an ISO 8608 class C road at 20 m/s.

The design for an ideal actuator promised a weighted body acceleration of
about 0.97 m/s^2; through the EHA it rides worse than the uncommanded device
(its loop rings at the EHA's resonance, with a phase margin of 45 deg) and
draws power from the supply. The design made through the EHA keeps 72 deg
of phase margin and rides better than the uncommanded device.
"""

import matplotlib.pyplot as plt
import numpy as np

from emdamper import EHA
from emdamper.control import compare_designs
from emdamper.vehicle import quarter_car, transmissibility

car = quarter_car("passenger")
result = compare_designs(car, EHA, ("ideal", "first-order:10", "absorber"), road="C", speed=20.0)
print(result.to_markdown())

f = np.geomspace(0.3, 50.0, 600)
fig, (top, bottom) = plt.subplots(
    2, 1, figsize=(6.5, 6.0), gridspec_kw={"height_ratios": [3, 2]}, layout="constrained"
)
for name, loop in result.loops.items():
    top.loglog(f, np.abs(transmissibility(loop, "body_acceleration", f)), label=name)
top.set(
    xlabel="frequency [Hz]",
    ylabel="body acceleration / road [1/s^2]",
    title="LQR designs run on the EHA (passenger quarter car)",
)
top.grid(True, which="both", alpha=0.4)
top.legend()
names = list(result.rows)
delivered = [result.rows[n]["weighted_body_acceleration_rms"] for n in names]
promised = [result.rows[n]["promised_weighted_body_acceleration_rms"] for n in names]
x = np.arange(len(names))
bottom.bar(x - 0.2, delivered, 0.4, label="on the EHA")
bottom.bar(x + 0.2, promised, 0.4, label="promised by the design model")
bottom.set_xticks(x, names)
bottom.set(ylabel="Wk-weighted RMS [m/s^2]", title="Class C at 20 m/s", ylim=(0.0, 1.9))
bottom.legend(fontsize="small", loc="upper left", ncols=2)
plt.show()

# %%
# The trade-off: designs over the acceleration's weight
# -----------------------------------------------------
#
# One call designs an LQR for each weight and runs it on the EHA. Designed
# for an ideal force, no weight on comfort makes the EHA ride better than it
# does uncommanded: the loop rings at the EHA's resonance, and past a point
# more force even makes the ride worse. Designed through the EHA, comfort
# improves steadily with the force spent.

from matplotlib.ticker import NullFormatter

from emdamper.control import DEFAULT_WEIGHTS, weight_sweep

q_acc = np.geomspace(0.05, 50.0, 12)
fig, ax = plt.subplots(figsize=(6.5, 4.0), layout="constrained")
for model in ("ideal", "absorber"):
    sweep = weight_sweep(car, EHA, {**DEFAULT_WEIGHTS, "body_acceleration": q_acc}, model)
    ax.plot(
        sweep.metrics["actuator_force_rms"],
        sweep.metrics["weighted_body_acceleration_rms"],
        "o-",
        label=f"designed on the {model} model",
    )
ax.axhline(
    result.rows["uncommanded"]["weighted_body_acceleration_rms"],
    color="grey",
    ls=":",
    label="uncommanded EHA",
)
ax.set(
    xscale="log",
    xlabel="machine force RMS on the EHA [N]",
    ylabel="Wk-weighted RMS on the EHA [m/s^2]",
    title="Trade-off over q_acc = 0.05 to 50 (the other weights fixed)",
)
ax.xaxis.set_minor_formatter(NullFormatter())
ax.legend()
plt.show()
