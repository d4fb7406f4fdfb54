"""The full car: a body in heave, pitch and roll on four corners, and its presets.

A rigid body of mass ``m_s``, roll inertia ``I_x`` and pitch inertia
``I_y`` rests on four suspensions: the front axle ``a`` ahead of its centre
of mass with track ``track_f``, the rear ``b`` behind with ``track_r``. The
corners, in order: front left, front right, rear left, rear right. A
corner's values are its axle's (``m_uf``, ``k_sf`` ... the same left and
right) unless ``overrides`` gives that corner its own. Each axle may have
an anti-roll bar [N m/rad].

For the handling inputs the body's centre of gravity is ``h_cg`` above the
ground, the front and rear roll centres ``h_rf`` and ``h_rr`` (the roll
axis joins them) and the pitch centre ``h_pc``: a lateral acceleration
``a_y`` rolls the body with the moment ``m_s a_y (h_cg - h_ra)``, ``h_ra``
the roll axis's height under the centre of gravity, and a longitudinal one
``a_x`` pitches it with ``m_s a_x (h_cg - h_pc)``; the rest of the load
transfer goes through the links to the tyres directly
(:mod:`emdamper.vehicle.full_ride`).

The assembly with force elements and laws is
:func:`emdamper.vehicle.full_ride.build_full_ride`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import ClassVar

import numpy as np

from emdamper.errors import InputError
from emdamper.parameters import Family, validate_non_negative, validate_positive
from emdamper.vehicle.quarter_car import GRAVITY

__all__ = [
    "CORNERS",
    "CORNER_BY_SUFFIX",
    "CORNER_KEYS",
    "FULL_CARS",
    "SUFFIXES",
    "FullCar",
    "full_car",
]

#: The physical fields and their units.
UNITS = {
    "m_s": "kg",
    "I_x": "kg m^2",
    "I_y": "kg m^2",
    "a": "m",
    "b": "m",
    "track_f": "m",
    "track_r": "m",
    "m_uf": "kg",
    "m_ur": "kg",
    "k_sf": "N/m",
    "k_sr": "N/m",
    "k_tf": "N/m",
    "k_tr": "N/m",
    "c_sf": "N s/m",
    "c_sr": "N s/m",
    "c_tf": "N s/m",
    "c_tr": "N s/m",
    "k_arb_f": "N m/rad",
    "k_arb_r": "N m/rad",
    "h_cg": "m",
    "h_rf": "m",
    "h_rr": "m",
    "h_pc": "m",
}
#: The fields that may be left out (0 by default).
OPTIONAL = ("c_sf", "c_sr", "c_tf", "c_tr", "k_arb_f", "k_arb_r", "h_cg", "h_rf", "h_rr", "h_pc")

#: The corners, in the order of every per-corner quantity.
CORNERS = ("front_left", "front_right", "rear_left", "rear_right")
#: Each corner's signal suffix (the front left's signals carry none).
SUFFIXES = ("", "_front_right", "_rear_left", "_rear_right")
#: The corner a signal's suffix names.
CORNER_BY_SUFFIX = dict(zip(SUFFIXES, CORNERS, strict=True))
#: The quantities a corner may override, with their units.
CORNER_KEYS = {"m_u": "kg", "k_s": "N/m", "k_t": "N/m", "c_s": "N s/m", "c_t": "N s/m"}
# A corner's own quantities that must be positive.
_POSITIVE_CORNER = ("m_u", "k_s", "k_t")


@dataclass(frozen=True, kw_only=True, eq=False)
class FullCar(Family):
    """A full-car model (heave, pitch, roll and four wheels).

    Parameters
    ----------
    m_s : float
        Body mass [kg].
    I_x, I_y : float
        Body roll and pitch inertias about its centre of mass [kg m^2].
    a, b : float
        Distance from the centre of mass to the front and rear axles [m].
    track_f, track_r : float
        Front and rear track widths [m].
    m_uf, m_ur : float
        One front and one rear unsprung mass [kg].
    k_sf, k_sr : float
        One front and one rear suspension spring [N/m].
    k_tf, k_tr : float
        One front and one rear tyre stiffness [N/m].
    c_sf, c_sr : float
        One front and one rear passive damper [N s/m], default 0.
    c_tf, c_tr : float
        One front and one rear tyre damping [N s/m], default 0.
    k_arb_f, k_arb_r : float
        Front and rear anti-roll bars [N m/rad], default 0.
    h_cg : float
        Height of the centre of gravity above the ground [m], default 0
        (no handling moments).
    h_rf, h_rr : float
        Front and rear roll-centre heights [m], default 0.
    h_pc : float
        Pitch-centre height [m], default 0.
    overrides : mapping of str to mapping of str to float
        Per corner (a name of :data:`CORNERS`), its own ``m_u`` [kg],
        ``k_s``, ``k_t`` [N/m], ``c_s``, ``c_t`` [N s/m] where the car is
        not symmetric.
    name, description : str

    Fields given as arrays that broadcast together make a family of cars
    (a sweep); ``car[i]`` is one of them, and the assembly builds each
    design's loop.

    """

    m_s: float
    I_x: float
    I_y: float
    a: float
    b: float
    track_f: float
    track_r: float
    m_uf: float
    m_ur: float
    k_sf: float
    k_sr: float
    k_tf: float
    k_tr: float
    c_sf: float = 0.0
    c_sr: float = 0.0
    c_tf: float = 0.0
    c_tr: float = 0.0
    k_arb_f: float = 0.0
    k_arb_r: float = 0.0
    h_cg: float = 0.0
    h_rf: float = 0.0
    h_rr: float = 0.0
    h_pc: float = 0.0
    overrides: Mapping[str, Mapping[str, float]] = field(
        default_factory=lambda: MappingProxyType({})
    )
    name: str = "full car"
    description: str = ""

    FAMILY_FIELDS: ClassVar[tuple[str, ...]] = tuple(UNITS)
    FAMILY_KIND: ClassVar[str] = "full car"

    def __post_init__(self) -> None:
        self._validate_fields(UNITS, positive=tuple(k for k in UNITS if k not in OPTIONAL))
        self._check_family()
        for name in UNITS:
            value = getattr(self, name)
            object.__setattr__(self, name, float(value) if np.ndim(value) == 0 else value)
        checked: dict[str, Mapping[str, float]] = {}
        for corner, values in dict(self.overrides).items():
            if corner not in CORNERS:
                raise InputError(
                    f"overrides: unknown corner {corner!r}; the corners are {', '.join(CORNERS)}"
                )
            own = {}
            for key, value in dict(values).items():
                if key not in CORNER_KEYS:
                    raise InputError(
                        f"overrides.{corner}: unknown key {key!r}; a corner may set "
                        f"{', '.join(CORNER_KEYS)}"
                    )
                check = validate_positive if key in _POSITIVE_CORNER else validate_non_negative
                own[key] = float(check(f"overrides.{corner}.{key}", value, CORNER_KEYS[key]))
            checked[corner] = MappingProxyType(own)
        object.__setattr__(self, "overrides", MappingProxyType(checked))

    @property
    def wheelbase(self) -> float:
        """``a + b`` [m]."""
        return self.a + self.b

    @property
    def positions(self) -> tuple[tuple[float, float], ...]:
        """Each corner's ``(x, y)`` from the centre of mass [m], forward and to the left."""
        f, r = self.track_f / 2.0, self.track_r / 2.0
        return ((self.a, f), (self.a, -f), (-self.b, r), (-self.b, -r))

    def axle(self, name: str) -> tuple[float, float, float, float]:
        """A corner quantity, per corner: its axle's value unless the corner overrides it.

        Parameters
        ----------
        name : str
            ``m_u``, ``k_s``, ``k_t``, ``c_s`` or ``c_t``.

        Returns
        -------
        tuple of float
            Front left, front right, rear left, rear right [its unit].

        """
        front, rear = getattr(self, name + "f"), getattr(self, name + "r")
        axles = (front, front, rear, rear)
        return tuple(  # type: ignore[return-value]
            self.overrides.get(corner, {}).get(name, value)
            for corner, value in zip(CORNERS, axles, strict=True)
        )

    @property
    def roll_axis_height(self) -> float:
        """The roll axis's height under the centre of gravity [m]: ``(h_rf b + h_rr a)/(a + b)``."""
        return (self.h_rf * self.b + self.h_rr * self.a) / self.wheelbase

    @property
    def static_loads(self) -> tuple[float, float, float, float]:
        """Static tyre loads [N], per corner: half its axle's share of the body, and its wheel.

        The body's share of each axle from statics, split evenly left and
        right (a car levelled on its centre line), and each corner's own
        wheel.
        """
        front = self.m_s * GRAVITY * self.b / (2 * self.wheelbase)
        rear = self.m_s * GRAVITY * self.a / (2 * self.wheelbase)
        m_u = self.axle("m_u")
        return tuple(  # type: ignore[return-value]
            share + m * GRAVITY for share, m in zip((front, front, rear, rear), m_u, strict=True)
        )


# A mid-size passenger car, the same car as the half car's preset
# ``passenger-half`` (whose body is half of this one's): representative
# values of our own choosing, not a measured car.
_PASSENGER = FullCar(
    m_s=1200.0,
    I_x=450.0,
    I_y=1800.0,
    a=1.2,
    b=1.5,
    track_f=1.55,
    track_r=1.5,
    m_uf=45.0,
    m_ur=40.0,
    k_sf=28e3,
    k_sr=24e3,
    k_tf=200e3,
    k_tr=200e3,
    c_sf=1800.0,
    c_sr=1600.0,
    k_arb_f=20e3,
    k_arb_r=8e3,
    h_cg=0.55,
    h_rf=0.05,
    h_rr=0.10,
    h_pc=0.0,
    name="passenger-full",
    description="A mid-size passenger car of 1200 kg (450 and 1800 kg m^2 in roll and "
    "pitch), tracks 1.55 and 1.50 m, anti-roll bars 20 and 8 kN m/rad, centre of gravity "
    "0.55 m high: representative values of our choosing, the car whose one side is "
    "passenger-half (steady roll gradient 4.3 deg/g on its tyres).",
)

#: Full-car presets by lower-case name.
FULL_CARS = MappingProxyType({car.name: car for car in (_PASSENGER,)})


def full_car(name: str) -> FullCar:
    """A full-car preset by name.

    Parameters
    ----------
    name : str
        ``"passenger-full"`` (any case).

    Returns
    -------
    FullCar
        The preset.

    Raises
    ------
    InputError
        For an unknown name; the message lists the valid ones.

    """
    try:
        return FULL_CARS[name.lower()]
    except KeyError:
        raise InputError(
            f"unknown full car {name!r}: valid presets are {', '.join(FULL_CARS)}"
        ) from None
