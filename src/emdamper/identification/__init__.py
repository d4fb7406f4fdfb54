"""Identification: the lumped parameters, and the machine's constants, from test-rig data.

The pipeline of the wing, one module each::

    fitting (shared machinery) -> frequency_fit -> spectra -> time_fit
                                                           -> electrical_fit
    synthesis (seeded synthetic data for every route)

* :mod:`~emdamper.identification.fitting` — log-parameters, the solver,
  AIC, the uncertainty and identifiability report;
* :mod:`~emdamper.identification.frequency_fit` —
  :class:`~emdamper.identification.frequency_fit.FrequencyData` and
  :func:`~emdamper.identification.frequency_fit.fit_frequency`;
* :mod:`~emdamper.identification.spectra` — records to frequency data
  (sine-fit phasors, Welch ``H1``);
* :mod:`~emdamper.identification.time_fit` — the direct route,
  :func:`~emdamper.identification.time_fit.fit_time`;
* :mod:`~emdamper.identification.electrical_fit` — the machine's constants
  from its current and voltage;
* :mod:`~emdamper.identification.synthesis` — synthetic records and data.
"""

from emdamper.identification.electrical_fit import CONSTANTS, ElectricalFit, fit_electrical
from emdamper.identification.fitting import FitResult
from emdamper.identification.frequency_fit import FrequencyData, fit_frequency
from emdamper.identification.spectra import record_spectra, records_data, records_to_frequency
from emdamper.identification.synthesis import (
    synthesize_dyno,
    synthesize_electrical,
    synthesize_frequency,
    synthesize_record,
)
from emdamper.identification.time_fit import fit_time

__all__ = [
    "CONSTANTS",
    "ElectricalFit",
    "FitResult",
    "FrequencyData",
    "fit_electrical",
    "fit_frequency",
    "fit_time",
    "record_spectra",
    "records_data",
    "records_to_frequency",
    "synthesize_dyno",
    "synthesize_electrical",
    "synthesize_frequency",
    "synthesize_record",
]
