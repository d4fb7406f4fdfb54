"""
Compare two technologies at one damping gain
============================================

A hydraulic and a mechanical absorber asked for the same viscous damping
``c_a``: where does each deliver it, where does it turn into an inerter, and
where does the law push energy into the suspension (the active band)?
"""

import matplotlib.pyplot as plt
import numpy as np

from emdamper import EHA, ROT, compare, response

c_a = 2000.0  # [N s/m]
table = compare([EHA, ROT], c_a=c_a)
print(table.render("table"))

f = np.logspace(-1, 3, 800)  # [Hz]
fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
for device in (EHA, ROT):
    r = response(device.parameters, "c_t", f, c_a=c_a)
    top.loglog(f, r.magnitude, label=device.name)
    bottom.semilogx(f, r.response.real, label=device.name)
top.axhline(c_a, color="grey", ls=":", label="the law asked for")
top.set(ylabel="|c_t| [N s/m]", title=f"c_t for c_a = {c_a:.0f} N s/m")
bottom.axhline(0.0, color="grey", lw=0.8)
bottom.set(xlabel="frequency [Hz]", ylabel="Re c_t [N s/m]")
bottom.set_yscale("symlog", linthresh=100.0)
top.legend()
fig.tight_layout()
plt.show()
