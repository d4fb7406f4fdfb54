"""emdamper: dynamics of electromagnetic shock absorbers.

The generalized five-parameter model of ``MODEL.md``: an equivalent mass and
damping, a leakage damping and a compliant transmission between an ideal
force source and the suspension. The pipeline::

    parameters -> network -> frequency | features -> comparison -> plotting | io -> report -> cli

Everything is in SI units; frequencies in hertz carry the suffix ``_hz``.
``import emdamper`` does not import matplotlib, pint, sympy or python-control.

Examples
--------
>>> import emdamper
>>> rot = emdamper.preset("rot")
>>> f = emdamper.features(rot.parameters)
>>> round(f.resonance_frequency_hz, 2)
29.47

"""

from emdamper.comparison import Comparison, compare
from emdamper.device import Device
from emdamper.errors import InputError
from emdamper.features import Features, features
from emdamper.frequency import FrequencyResponse, frequency_grid, phase_deg, response
from emdamper.network import StateSpace, denominator, evaluate, state_space, transfer_function
from emdamper.parameters import Parameters
from emdamper.presets import EHA, PRESETS, ROT, preset
from emdamper.rational import Rational
from emdamper.transmission import (
    RotaryDesign,
    Stage,
    reflect_stages,
    tau_from_ball_screw,
    tau_from_lever,
    tau_from_modelica_ratio,
    tau_from_pump,
    tau_from_simscape_lead,
    tau_to_modelica_ratio,
    tau_to_simscape_lead,
)

__version__ = "0.1.0"

__all__ = [
    "EHA",
    "PRESETS",
    "ROT",
    "Comparison",
    "Device",
    "Features",
    "FrequencyResponse",
    "InputError",
    "Parameters",
    "Rational",
    "RotaryDesign",
    "Stage",
    "StateSpace",
    "__version__",
    "compare",
    "denominator",
    "evaluate",
    "features",
    "frequency_grid",
    "phase_deg",
    "preset",
    "reflect_stages",
    "response",
    "state_space",
    "tau_from_ball_screw",
    "tau_from_lever",
    "tau_from_modelica_ratio",
    "tau_from_pump",
    "tau_from_simscape_lead",
    "tau_to_modelica_ratio",
    "tau_to_simscape_lead",
    "transfer_function",
]
