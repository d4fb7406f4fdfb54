"""
A design study: passive damping against the law's gain
=======================================================

A quarter car with the ROT under the viscous law: 31 passive dampers
times 21 law gains, run as one study into a Zarr store. The map shows the
ISO 2631-1 weighted body acceleration with the suspension-travel limit
(20 mm RMS) drawn, and in grey the gains at which the ROT's loop goes
unstable (no metric); beside it, the designs that trade comfort against
road holding best (the Pareto front of the feasible ones).
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from emdamper.study import pareto_front
from emdamper.study.run import run_study
from emdamper.study.spec import study_from_toml

study = study_from_toml(
    """
device = "rot"
vehicle = "matlab"
law = { name = "viscous", c_a = 1000.0 }
road = { class = "C", speed = 20.0 }
metrics = ["weighted_body_acceleration_rms", "dynamic_tyre_load_rms",
           "suspension_deflection_rms", "stable"]
[variables]
"vehicle.c_s" = { linspace = [0.0, 3000.0, 31] }
"law.c_a" = { logspace = [2.0, 4.0, 21] }
[constraints]
suspension_deflection_rms = { max = "20 mm" }
stable = true
[objectives]
minimize = ["weighted_body_acceleration_rms", "dynamic_tyre_load_rms"]
""",
    "damping.toml",
)
results = run_study(study, Path(tempfile.mkdtemp()) / "damping.zarr")
c_s, c_a = results["vehicle.c_s"].values, results["law.c_a"].values
comfort = results["weighted_body_acceleration_rms"].values
travel = results["suspension_deflection_rms"].values
tyre = results["dynamic_tyre_load_rms"].values
feasible = (travel <= 0.02) & (results["stable"].values == 1.0)

objectives = np.column_stack([comfort.ravel(), tyre.ravel()])
objectives[~feasible.ravel()] = np.nan  # infeasible designs take no part
front = pareto_front(objectives)
print(f"{feasible.sum()} of {feasible.size} designs feasible, {front.size} on the front")

fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4.2))
mesh = left.pcolormesh(c_a, c_s, comfort, shading="nearest", cmap="viridis")
left.contour(c_a, c_s, travel, levels=[0.02], colors="white", linewidths=1.5)
left.set_facecolor("0.85")  # unstable designs have no metrics
left.set(
    xscale="log",
    xlabel="law gain c_a [N s/m]",
    ylabel="passive damper c_s [N s/m]",
    title="weighted body acceleration (white: 20 mm travel)",
)
fig.colorbar(mesh, ax=left, label="[m/s^2]")
right.plot(comfort[feasible], tyre[feasible], ".", color="0.7", label="feasible designs")
order = front[np.argsort(objectives[front, 0])]
right.plot(objectives[order, 0], objectives[order, 1], "o-", label="Pareto front")
right.set(
    xlabel="weighted body acceleration [m/s^2]",
    ylabel="dynamic tyre load [N]",
    title="comfort against road holding",
)
right.legend()
fig.tight_layout()
plt.show()
