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

__all__ = ["EHA", "PAPER", "PRESETS", "ROT", "TABLE_2", "preset"]

_SOURCE = (
    "lumped parameters identified on the prototype (the case studies of "
    "'A Generalized Model to Describe Electromagnetic Shock Absorbers')"
)

#: The electro-hydrostatic prototype of the paper (pump and cylinder).
EHA = Device(
    name="EHA",
    parameters=Parameters(m_eq=100.0, c_eq=1000.0, c_1=1.7e4, c_m=50.0, k_m=3.2e4),
    description="Electro-hydrostatic absorber: PMSM, gerotor pump, monotube cylinder; " + _SOURCE,
)

#: The electro-mechanical rotary prototype of the paper (gearbox and rocker arm).
ROT = Device(
    name="ROT",
    parameters=Parameters(m_eq=5.6, c_eq=250.0, c_1=math.inf, c_m=50.0, k_m=2e5),
    description="Electro-mechanical rotary absorber: PMSM, two-stage planetary multiplier, "
    "rocker arm and rod; " + _SOURCE,
)

#: The paper's title, as every output that reproduces it cites it.
PAPER = "A Generalized Model to Describe Electromagnetic Shock Absorbers"

#: The paper's Table 2: the dynamic features of each prototype as published
#: (read off its figures), by the names of :class:`~emdamper.features.Features`.
TABLE_2: MappingProxyType[str, MappingProxyType[str, float]] = MappingProxyType(
    {
        "EHA": MappingProxyType(
            {
                "resonance_frequency_hz": 2.6,
                "static_force_gain": 0.95,
                "resonant_force_gain": 1.5,
                "static_impedance_gain": 948.0,
                "resonant_impedance_gain": 2931.0,
                "peak_phase_deg": -161.0,
            }
        ),
        "ROT": MappingProxyType(
            {
                "resonance_frequency_hz": 30.0,
                "static_force_gain": 1.0,
                "resonant_force_gain": 3.6,
                "static_impedance_gain": 250.0,
                "resonant_impedance_gain": 3837.0,
                "peak_phase_deg": -124.0,
            }
        ),
    }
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
