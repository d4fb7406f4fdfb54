"""The half car: bounce and pitch, with an absorber at each axle.

A rigid body of mass ``m_s`` and pitch inertia ``I_y`` rests on a front and a
rear suspension, ``a`` ahead of and ``b`` behind its centre of mass: one
side of a car, half its body's mass and pitch inertia on one front and one
rear corner, the corners' springs, tyres and wheels as they are (a car
whose left and right differ needs the full car). Each
corner has its own wheel, spring, passive damper, tyre and (optionally)
absorber, which may differ front and rear. Small pitch angles ``theta``
(nose up): the body mounts move ``z + a theta`` (front) and ``z - b theta``
(rear).

States: ``suspension_deflection`` front and rear [m], body heave speed
``v_z`` [m/s], pitch rate ``omega`` [rad/s], ``tyre_deflection`` front and
rear [m], wheel speeds front and rear [m/s], then the front absorber's and
the rear absorber's states. Inputs: the road speed under the front wheel
and the same road ``a + b`` behind it under the rear wheel (the model's
``lags``). The model keeps this geometry; a stationary analysis
(:mod:`emdamper.vehicle.metrics`), a transmissibility or a time run
(:mod:`emdamper.vehicle.simulation`) takes the speed ``V`` and treats the
delay ``(a + b) / V`` exactly.

When ``I_y = m_s a b`` the two corners decouple into quarter cars of sprung
masses ``m_s b/(a + b)`` (front) and ``m_s a/(a + b)`` (rear): a classical
check, used by the tests.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from emdamper.device import Device
from emdamper.errors import InputError
from emdamper.machine import Machine
from emdamper.parameters import Family, Parameters
from emdamper.simulation.forms import QuadraticForm
from emdamper.vehicle.corner import (
    Corner,
    build_commands,
    couple,
    element_plant,
    open_car,
    pick,
)
from emdamper.vehicle.loop import Law, RideModel
from emdamper.vehicle.quarter_car import GRAVITY

__all__ = ["HALF_CARS", "STATES", "HalfCar", "build_half_ride", "half_car"]

Array = NDArray[np.float64]

#: The physical fields and their units.
_UNITS = {
    "m_s": "kg",
    "I_y": "kg m^2",
    "a": "m",
    "b": "m",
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
}

# State indices.
_DF, _DR, _VZ, _W, _TF, _TR, _UF, _UR = range(8)
#: The half car's own states, in order (the absorbers' follow, front then
#: rear, ``absorber_*_front`` and ``absorber_*_rear``).
STATES = (
    "suspension_deflection",
    "suspension_deflection_rear",
    "heave_speed",
    "pitch_rate",
    "tyre_deflection",
    "tyre_deflection_rear",
    "wheel_speed",
    "wheel_speed_rear",
)


@dataclass(frozen=True, kw_only=True, eq=False)
class HalfCar(Family):
    """A half-car model (bounce and pitch).

    Parameters
    ----------
    m_s : float
        Body mass [kg].
    I_y : float
        Body pitch inertia about its centre of mass [kg m^2].
    a, b : float
        Distance from the centre of mass to the front and rear axles [m].
    m_uf, m_ur : float
        Front and rear unsprung masses [kg].
    k_sf, k_sr : float
        Front and rear suspension springs [N/m].
    k_tf, k_tr : float
        Front and rear tyre stiffnesses [N/m].
    c_sf, c_sr : float
        Front and rear passive dampers [N s/m], default 0.
    c_tf, c_tr : float
        Front and rear tyre damping [N s/m], default 0.
    name, description : str

    """

    m_s: float
    I_y: float
    a: float
    b: float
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
    name: str = "half car"
    description: str = ""

    FAMILY_FIELDS: ClassVar[tuple[str, ...]] = tuple(_UNITS)
    FAMILY_KIND: ClassVar[str] = "half car"

    def __post_init__(self) -> None:
        self._validate_fields(_UNITS, positive=tuple(k for k in _UNITS if not k.startswith("c_")))
        # One car: every field a float (a half car has no family sweeps).
        for name in _UNITS:
            value = getattr(self, name)
            if np.ndim(value) != 0:
                raise InputError(
                    f"{name} has shape {np.shape(value)}: a half car takes one value per field"
                )
            object.__setattr__(self, name, float(value))

    @property
    def wheelbase(self) -> float:
        """``a + b`` [m]."""
        return self.a + self.b

    @property
    def static_loads(self) -> tuple[float, float]:
        """Static front and rear tyre loads [N]."""
        front = self.m_s * GRAVITY * self.b / self.wheelbase + self.m_uf * GRAVITY
        rear = self.m_s * GRAVITY * self.a / self.wheelbase + self.m_ur * GRAVITY
        return front, rear


# One side of the car: half the body's mass and pitch inertia on one front
# and one rear corner, each corner's values as they are.
_PASSENGER = HalfCar(
    m_s=600.0,
    I_y=900.0,
    a=1.2,
    b=1.5,
    m_uf=45.0,
    m_ur=40.0,
    k_sf=28e3,
    k_sr=24e3,
    k_tf=200e3,
    k_tr=200e3,
    c_sf=1800.0,
    c_sr=1600.0,
    name="passenger-half",
    description="One side of a mid-size passenger car of 1200 kg and 1800 kg m^2 in "
    "pitch: half its body on one front and one rear corner (undamped body modes "
    "1.38 and 1.54 Hz, wheel hop 11.3 and 11.9 Hz).",
)

#: Half-car presets by lower-case name.
HALF_CARS = MappingProxyType({h.name: h for h in (_PASSENGER,)})


def half_car(name: str) -> HalfCar:
    """A half-car preset by name.

    Parameters
    ----------
    name : str
        ``"passenger-half"`` (any case).

    Returns
    -------
    HalfCar
        The preset.

    Raises
    ------
    InputError
        For an unknown name; the message lists the valid ones.

    """
    try:
        return HALF_CARS[name.lower()]
    except KeyError:
        raise InputError(
            f"unknown half car {name!r}: valid presets are {', '.join(HALF_CARS)}"
        ) from None


def build_half_ride(
    car: HalfCar,
    front: Parameters | Device | str | None,
    rear: Parameters | Device | str | None,
    law: Law | None = None,
    rear_law: Law | None = None,
    machine: Machine | None = None,
    mode: str = "ideal",
    R_ext: float | None = None,
    label: str = "",
) -> RideModel:
    """Assemble the half car with a force element at each axle.

    Parameters
    ----------
    car : HalfCar
        The vehicle.
    front, rear : Parameters, Device, "ideal" or None
        The elements at the front and rear axles (one device each).
    law, rear_law : Law, optional
        The front law, and the rear one (the front's by default). Skyhook
        feeds back the body's speed at that axle's mount.
    machine : Machine, optional
        The absorbers' machine, for ``mode`` ``"current"`` or ``"shunt"``.
    mode : {"ideal", "current", "shunt"}
        How each machine is represented, as for
        :func:`~emdamper.vehicle.quarter_car.build_ride`.
    R_ext : float, optional
        Shunt resistance [ohm].
    label : str
        For tables.

    Returns
    -------
    RideModel
        The closed loop with two road inputs: the front wheel's, and the
        rear wheel's ``a + b`` behind it (``lags``); each analysis takes the
        speed that turns this distance into a delay.

    """
    law = law if law is not None else Law()
    rear_law = rear_law if rear_law is not None else law
    front, rear = (e.parameters if isinstance(e, Device) else e for e in (front, rear))
    plants = [element_plant(e, machine, mode, R_ext) for e in (front, rear)]
    for element in (front, rear):
        if isinstance(element, Parameters) and element.shape != ():
            raise InputError("the half car takes one device per axle")
    sizes = [p.n_states if p is not None else 0 for p in plants]
    n = 8 + sum(sizes)
    offsets = (8, 8 + sizes[0])
    body_front = pick(n, _VZ) + car.a * pick(n, _W)
    body_rear = pick(n, _VZ) - car.b * pick(n, _W)
    corners = [
        couple(front, law, body_front, pick(n, _UF), offsets[0], plants[0], mode),
        couple(rear, rear_law, body_rear, pick(n, _UR), offsets[1], plants[1], mode),
    ]
    A, B = _equations(car, corners, offsets, sizes)
    outputs = _outputs(car, corners, A, B)
    v_front, v_rear = body_front - pick(n, _UF), body_rear - pick(n, _UR)
    forms = {
        "passive_damper": QuadraticForm.product(v_front, v_front, car.c_sf),
        "passive_damper_rear": QuadraticForm.product(v_rear, v_rear, car.c_sr),
        **{f"{k}_front": v for k, v in corners[0].forms.items()},
        **{f"{k}_rear": v for k, v in corners[1].forms.items()},
    }
    harvests = [c.harvest for c in corners if c.harvest is not None]
    electrical: dict[str, QuadraticForm] = {}
    for corner in corners:
        for name, form in corner.electrical.items():
            electrical[name] = electrical[name] + form if name in electrical else form
    weights = np.zeros(n)
    weights[:8] = 0.5 * np.array(
        [car.k_sf, car.k_sr, car.m_s, car.I_y, car.k_tf, car.k_tr, car.m_uf, car.m_ur]
    )
    directions = (
        pick(n, _VZ) / car.m_s + car.a * pick(n, _W) / car.I_y - pick(n, _UF) / car.m_uf,
        pick(n, _VZ) / car.m_s - car.b * pick(n, _W) / car.I_y - pick(n, _UR) / car.m_ur,
    )
    open_loop = commands = None
    if mode != "shunt":
        placed = list(zip(corners, offsets, directions, ("", "_rear"), strict=True))
        accelerations = {"body_acceleration": _VZ, "pitch_acceleration": _W}
        open_loop = open_car(placed, (A, B), outputs, accelerations)
        commands = build_commands(placed, outputs, accelerations)
    names = [*STATES]
    for plant, suffix in zip(plants, ("front", "rear"), strict=True):
        names += [f"absorber_{state}_{suffix}" for state in (plant.states if plant else ())]
    return RideModel(
        A=A,
        B=B,
        outputs=outputs,
        forms=forms,
        harvest_form=sum(harvests[1:], harvests[0]) if harvests else None,
        electrical_forms=electrical,
        vehicle=car,
        label=label,
        lags=(0.0, car.wheelbase),
        static_loads=dict(
            zip(("dynamic_tyre_load", "dynamic_tyre_load_rear"), car.static_loads, strict=True)
        ),
        energy_weights=weights,
        open_loop=open_loop,
        state_names=tuple(names),
        commands=commands,
    )


def _equations(
    car: HalfCar, corners: list[Corner], offsets: tuple[int, int], sizes: list[int]
) -> tuple[Array, Array]:
    """``A`` and ``B`` of the closed loop (module docstring's states and inputs)."""
    n = 8 + sum(sizes)
    A = np.zeros((n, n))
    for corner, offset, size in zip(corners, offsets, sizes, strict=True):
        if corner.rows is not None:
            A[offset : offset + size] = corner.rows
    v_front = pick(n, _VZ) + car.a * pick(n, _W) - pick(n, _UF)
    v_rear = pick(n, _VZ) - car.b * pick(n, _W) - pick(n, _UR)
    # Forces of each suspension on the body (springs, passive dampers, absorbers).
    F_front = -car.k_sf * pick(n, _DF) - car.c_sf * v_front + corners[0].force
    F_rear = -car.k_sr * pick(n, _DR) - car.c_sr * v_rear + corners[1].force
    A[_DF], A[_DR] = v_front, v_rear
    A[_VZ] = (F_front + F_rear) / car.m_s
    A[_W] = (car.a * F_front - car.b * F_rear) / car.I_y
    A[_TF, _UF], A[_TR, _UR] = 1.0, 1.0
    A[_UF] = (-F_front - car.k_tf * pick(n, _TF) - car.c_tf * pick(n, _UF)) / car.m_uf
    A[_UR] = (-F_rear - car.k_tr * pick(n, _TR) - car.c_tr * pick(n, _UR)) / car.m_ur
    B = np.zeros((n, 2))
    B[_TF, 0], B[_TR, 1] = -1.0, -1.0
    B[_UF, 0], B[_UR, 1] = car.c_tf / car.m_uf, car.c_tr / car.m_ur
    return A, B


def _outputs(
    car: HalfCar, corners: list[Corner], A: Array, B: Array
) -> dict[str, tuple[Array, Array]]:
    """Every output's ``(C row, D)``; the accelerations are rows of the equations."""
    n = A.shape[0]
    none = np.zeros(2)
    return {
        "body_acceleration": (A[_VZ].copy(), B[_VZ].copy()),
        "pitch_acceleration": (A[_W].copy(), B[_W].copy()),
        "suspension_deflection": (pick(n, _DF), none),
        "suspension_deflection_rear": (pick(n, _DR), none),
        "tyre_deflection": (pick(n, _TF), none),
        "tyre_deflection_rear": (pick(n, _TR), none),
        "dynamic_tyre_load": (
            -(car.k_tf * pick(n, _TF) + car.c_tf * pick(n, _UF)),
            np.array([car.c_tf, 0.0]),
        ),
        "dynamic_tyre_load_rear": (
            -(car.k_tr * pick(n, _TR) + car.c_tr * pick(n, _UR)),
            np.array([0.0, car.c_tr]),
        ),
        "absorber_force": (corners[0].force, none),
        "absorber_force_rear": (corners[1].force, none),
        "actuator_force": (corners[0].actuator, none),
        "actuator_force_rear": (corners[1].actuator, none),
    }
