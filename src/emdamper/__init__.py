"""emdamper: dynamics of electromagnetic shock absorbers.

The generalized five-parameter model: an equivalent mass and damping, a
leakage damping and a compliant transmission between an ideal force source
and the suspension. The device core is at the top of the package; the wings
are subpackages, loaded on first use as attributes of the package::

    parameters -> network -> frequency | features | machine -> comparison
        -> simulation/ (the absorber in time)
        -> vehicle/ (the absorber in the car) | identification/ (from rig data)
        -> plotting | io/ -> report -> cli/

Everything is in SI units; frequencies in hertz carry the suffix ``_hz``.
``import emdamper`` does not import matplotlib, pint, sympy, numba or
python-control.

Examples
--------
>>> import emdamper
>>> rot = emdamper.preset("rot")
>>> f = emdamper.features(rot.parameters)
>>> round(f.resonance_frequency_hz, 2)
29.47

"""

import importlib
import sys
from types import ModuleType

from emdamper._moved import FINDER as _OLD_PATHS
from emdamper._version import __version__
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

#: Modules loaded on first use as attributes (PEP 562): the wings and the
#: modules that need optional or heavy libraries.
_LAZY = (
    "cli",
    "control",
    "identification",
    "interop",
    "io",
    "plotting",
    "report",
    "simulation",
    "symbolic",
    "vehicle",
)

if _OLD_PATHS not in sys.meta_path:
    sys.meta_path.append(_OLD_PATHS)


def __getattr__(name: str) -> ModuleType:
    if name in _LAZY:
        return importlib.import_module(f"emdamper.{name}")
    raise AttributeError(f"module 'emdamper' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*__all__, *_LAZY])
