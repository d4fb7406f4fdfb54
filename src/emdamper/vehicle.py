"""Vehicle models with the absorber between body and wheel: the quarter car.

``MODEL.md``, "Where the model is used". The quarter car has a sprung mass
``m_s`` (body), an unsprung mass ``m_u`` (wheel), the suspension spring
``k_s``, an optional passive damper ``c_s``, the tyre stiffness ``k_t`` and
an optional tyre damping ``c_tyre``. The absorber sits between body and
wheel: its free-end speed is ``v = v_s - v_u`` (body minus wheel), the force
``F`` it exerts on the suspension acts upward on the body and downward on the
wheel, and its inertance reacts to that relative acceleration only (never a
mass moving with the body or the wheel). Its states join the vehicle's.

States, in order: ``suspension_deflection = z_s - z_u`` [m], ``v_s`` [m/s],
``tyre_deflection = z_u - z_r`` [m], ``v_u`` [m/s], then the force element's
(absorber: ``delta``, ``v_eq`` and a machine state). The input is the road
speed ``dz_r/dt`` [m/s] (white for an ISO 8608 road with ``w = 2``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from types import MappingProxyType

from emdamper.errors import InputError
from emdamper.parameters import validate_value

__all__ = ["QUARTER_CARS", "QuarterCar", "quarter_car"]

GRAVITY = 9.80665  # [m/s^2], standard gravity, for the static tyre load


@dataclass(frozen=True, kw_only=True)
class QuarterCar:
    """A quarter-car model.

    Parameters
    ----------
    m_s : float
        Sprung mass [kg], > 0.
    m_u : float
        Unsprung mass [kg], > 0.
    k_s : float
        Suspension spring stiffness [N/m], > 0.
    k_t : float
        Tyre vertical stiffness [N/m], > 0.
    c_s : float
        Passive damper in parallel with the absorber [N s/m], >= 0.
    c_tyre : float
        Tyre damping [N s/m], >= 0.
    name : str
        For tables and legends.
    description : str
        Where the numbers come from.

    """

    m_s: float
    m_u: float
    k_s: float
    k_t: float
    c_s: float = 0.0
    c_tyre: float = 0.0
    name: str = "quarter car"
    description: str = ""

    def __post_init__(self) -> None:
        units = {
            "m_s": "kg",
            "m_u": "kg",
            "k_s": "N/m",
            "k_t": "N/m",
            "c_s": "N s/m",
            "c_tyre": "N s/m",
        }
        for name, unit in units.items():
            strict = name in ("m_s", "m_u", "k_s", "k_t")
            allowed = "finite and > 0" if strict else "finite and >= 0"
            value = validate_value(name, getattr(self, name), unit, allowed, 0.0, not strict)
            object.__setattr__(self, name, float(value))

    @property
    def static_tyre_load(self) -> float:
        """``(m_s + m_u) g`` [N]."""
        return (self.m_s + self.m_u) * GRAVITY

    @property
    def body_frequency_hz(self) -> float:
        """Undamped body mode ``sqrt(k_s k_t / (k_s + k_t) / m_s) / 2 pi`` [Hz]."""
        return math.sqrt(self.k_s * self.k_t / (self.k_s + self.k_t) / self.m_s) / (2 * math.pi)

    @property
    def wheel_frequency_hz(self) -> float:
        """Undamped wheel-hop mode ``sqrt((k_s + k_t) / m_u) / 2 pi`` [Hz]."""
        return math.sqrt((self.k_s + self.k_t) / self.m_u) / (2 * math.pi)

    def parameters(self) -> dict[str, float]:
        """The physical fields by name [SI]."""
        return {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if f.name not in ("name", "description")
        }


_MATLAB = QuarterCar(
    m_s=300.0,
    m_u=60.0,
    k_s=16e3,
    k_t=190e3,
    c_s=1000.0,
    name="matlab",
    description="The quarter car of the MATLAB Robust Control Toolbox example "
    "'Robust Control of an Active Suspension': body 300 kg, wheel 60 kg, "
    "suspension 16 kN/m and 1000 N s/m, tyre 190 kN/m.",
)
_PASSENGER = QuarterCar(
    m_s=400.0,
    m_u=40.0,
    k_s=20e3,
    k_t=200e3,
    c_s=1500.0,
    name="passenger",
    description="A typical mid-size passenger car corner (a textbook set: body mode "
    "about 1.1 Hz, wheel hop about 11.8 Hz).",
)

#: Quarter-car presets by lower-case name.
QUARTER_CARS = MappingProxyType({q.name: q for q in (_MATLAB, _PASSENGER)})


def quarter_car(name: str) -> QuarterCar:
    """A quarter-car preset by name (any case); an unknown name lists the valid ones."""
    try:
        return QUARTER_CARS[name.lower()]
    except KeyError:
        raise InputError(
            f"unknown vehicle {name!r}: valid presets are {', '.join(QUARTER_CARS)}"
        ) from None
