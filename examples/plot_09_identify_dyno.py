"""
Identify a device from dyno records, with its uncertainty
=========================================================

Ten synthetic dynamometer records of the EHA with 1 % noise: the phasors of
each record give ``H_v`` at its frequency, the fit chooses between the leaky
and the rigid structure by AIC, and every parameter comes with a 95 %
interval and an identifiability verdict.
"""

import matplotlib.pyplot as plt
import numpy as np

from emdamper import EHA, response
from emdamper.identification import fit_frequency, records_to_frequency, synthesize_dyno

records = synthesize_dyno(
    EHA.parameters, 0.005, np.geomspace(0.5, 40.0, 10), noise=0.01, seed=0, cycles=10
)
data = records_to_frequency(records)
result = fit_frequency(data, "auto")
print(result)

f = np.logspace(-1, 2, 400)
fig, ax = plt.subplots(figsize=(6.5, 4))
ax.loglog(data.frequency_hz, np.abs(data.response), "o", label="measured (phasors)")
ax.loglog(f, np.abs(response(result.parameters, "H_v", f).response), label="fitted")
ax.loglog(f, np.abs(response(EHA.parameters, "H_v", f).response), ":", label="truth")
ax.set(xlabel="frequency [Hz]", ylabel="|H_v| [N s/m]")
ax.legend()
fig.tight_layout()
plt.show()
