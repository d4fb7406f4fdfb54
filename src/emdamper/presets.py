"""The two prototypes analysed in the paper, with their identified parameters.

Both parameter sets were identified on test-rig prototypes and are quoted
from the paper's table of lumped parameters (*A Generalized Model to
Describe Electromagnetic Shock Absorbers*):

* ``EHA`` — electro-hydrostatic: motor, gerotor pump and monotube cylinder
  with an accumulator. Internal leakage, large friction and inertia, a soft
  transmission dominated by the oil's bulk modulus.
* ``ROT`` — electro-mechanical rotary: motor, two-stage planetary multiplier,
  rocker arm and rod. No leakage (``c_1 = inf``), low friction, stiff gears.
"""

from __future__ import annotations

import math
from types import MappingProxyType

from emdamper.device import Device
from emdamper.errors import InputError
from emdamper.parameters import Parameters

__all__ = ["EHA", "PRESETS", "ROT", "preset"]

_SOURCE = (
    "lumped parameters identified on the prototype (the case studies of "
    "'A Generalized Model to Describe Electromagnetic Shock Absorbers')"
)

EHA = Device(
    name="EHA",
    parameters=Parameters(m_eq=100.0, c_eq=1000.0, c_1=1.7e4, c_m=50.0, k_m=3.2e4),
    description="Electro-hydrostatic absorber: PMSM, gerotor pump, monotube cylinder; " + _SOURCE,
)

ROT = Device(
    name="ROT",
    parameters=Parameters(m_eq=5.6, c_eq=250.0, c_1=math.inf, c_m=50.0, k_m=2e5),
    description="Electro-mechanical rotary absorber: PMSM, two-stage planetary multiplier, "
    "rocker arm and rod; " + _SOURCE,
)

#: Presets by upper-case name.
PRESETS = MappingProxyType({d.name: d for d in (EHA, ROT)})


def preset(name: str) -> Device:
    """Look up a preset by name, in any case.

    Parameters
    ----------
    name : str
        ``"EHA"`` or ``"ROT"`` (``"eha"``, ``"Rot"``, ... are accepted).

    Returns
    -------
    Device
        The prototype, with its lumped parameters and their source.

    Raises
    ------
    InputError
        For an unknown name; the message lists the valid ones.

    Examples
    --------
    >>> preset("rot").parameters.k_m
    200000.0

    """
    try:
        return PRESETS[name.upper()]
    except KeyError:
        valid = ", ".join(PRESETS)
        raise InputError(f"unknown preset {name!r}: valid presets are {valid}") from None
