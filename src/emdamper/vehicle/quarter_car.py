"""Vehicle models with the absorber between body and wheel: the quarter car.

The absorber in a vehicle model (the paper's first use of it). The quarter
car has a sprung mass ``m_s`` (body), an unsprung mass ``m_u`` (wheel), the suspension spring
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

from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from emdamper.device import Device
from emdamper.errors import InputError
from emdamper.machine import Machine
from emdamper.parameters import Family, Parameters, Value
from emdamper.simulation.forms import QuadraticForm
from emdamper.vehicle.corner import (
    Corner,
    LimitedCorner,
    build_commands,
    build_open_loop,
    couple,
    element_plant,
    pick,
)
from emdamper.vehicle.loop import Law, OpenLoop, RideModel

__all__ = ["GRAVITY", "QUARTER_CARS", "STATES", "QuarterCar", "build_ride", "quarter_car"]

Array = NDArray[np.float64]

#: Standard gravity [m/s^2], for the static tyre loads.
GRAVITY = 9.80665

_SD, _VS, _TD, _VU = 0, 1, 2, 3  # vehicle state indices
#: The quarter car's own states, in order (an absorber's follow, ``absorber_*``).
STATES = ("suspension_deflection", "body_speed", "tyre_deflection", "wheel_speed")


_PHYSICAL = {
    "m_s": "kg",
    "m_u": "kg",
    "k_s": "N/m",
    "k_t": "N/m",
    "c_s": "N s/m",
    "c_tyre": "N s/m",
}


@dataclass(frozen=True, kw_only=True, eq=False)
class QuarterCar(Family):
    """A quarter-car model, or a family of them for a design sweep.

    Array fields broadcast against each other (and, in
    :func:`emdamper.vehicle.quarter_car.build_ride`, against a device family): each element
    is one vehicle design.

    Parameters
    ----------
    m_s : float or array_like
        Sprung mass [kg], > 0.
    m_u : float or array_like
        Unsprung mass [kg], > 0.
    k_s : float or array_like
        Suspension spring stiffness [N/m], > 0.
    k_t : float or array_like
        Tyre vertical stiffness [N/m], > 0.
    c_s : float or array_like
        Passive damper in parallel with the absorber [N s/m], >= 0.
    c_tyre : float or array_like
        Tyre damping [N s/m], >= 0.
    name : str
        For tables and legends.
    description : str
        Where the numbers come from.

    """

    m_s: Value
    m_u: Value
    k_s: Value
    k_t: Value
    c_s: Value = 0.0
    c_tyre: Value = 0.0
    name: str = "quarter car"
    description: str = ""

    FAMILY_FIELDS: ClassVar[tuple[str, ...]] = tuple(_PHYSICAL)
    FAMILY_KIND: ClassVar[str] = "vehicle"

    def __post_init__(self) -> None:
        self._validate_fields(_PHYSICAL, positive=("m_s", "m_u", "k_s", "k_t"))
        self._check_family()

    def __getitem__(self, index: Any) -> QuarterCar:
        """One vehicle (or a sub-family) of a family, by NumPy index."""
        picked: QuarterCar = super().__getitem__(index)
        return picked

    @property
    def static_tyre_load(self) -> Value:
        """``(m_s + m_u) g`` [N]."""
        return _plain((np.add(self.m_s, self.m_u)) * GRAVITY)

    @property
    def body_frequency_hz(self) -> Value:
        """Undamped body mode ``sqrt(k_s k_t / (k_s + k_t) / m_s) / 2 pi`` [Hz]."""
        return _plain(np.sqrt(self.k_s * self.k_t / (self.k_s + self.k_t) / self.m_s) / (2 * np.pi))

    @property
    def wheel_frequency_hz(self) -> Value:
        """Undamped wheel-hop mode ``sqrt((k_s + k_t) / m_u) / 2 pi`` [Hz]."""
        return _plain(np.sqrt((self.k_s + self.k_t) / self.m_u) / (2 * np.pi))

    def parameters(self) -> dict[str, Value]:
        """The physical fields by name.

        Returns
        -------
        dict of str to float or numpy.ndarray
            ``m_s``, ``m_u`` [kg], ``k_s``, ``k_t`` [N/m], ``c_s``, ``c_tyre``
            [N s/m].

        """
        return {k: getattr(self, k) for k in _PHYSICAL}


def _plain(value: Any) -> Value:
    return float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)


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
    """A quarter-car preset by name.

    Parameters
    ----------
    name : str
        ``"matlab"`` or ``"passenger"`` (any case).

    Returns
    -------
    QuarterCar
        The preset, with its source in ``description``.

    Raises
    ------
    InputError
        For an unknown name; the message lists the valid ones.

    """
    try:
        return QUARTER_CARS[name.lower()]
    except KeyError:
        raise InputError(
            f"unknown vehicle {name!r}: valid presets are {', '.join(QUARTER_CARS)}"
        ) from None


def build_ride(
    vehicle: QuarterCar,
    element: Parameters | Device | str | None,
    law: Law | None = None,
    machine: Machine | None = None,
    mode: str = "ideal",
    R_ext: float | None = None,
    label: str = "",
) -> RideModel:
    """Assemble the quarter car with its force element and law.

    A family of devices (array :class:`~emdamper.parameters.Parameters`), of
    vehicles (array :class:`QuarterCar` fields), or both broadcast together,
    gives a batch of loops along leading axes, for design sweeps.

    Parameters
    ----------
    vehicle : QuarterCar
        The car, or a family of cars.
    element : Parameters, Device, "ideal" or None
        The force element between body and wheel: an absorber (or a family),
        an ideal actuator, or nothing (the passive damper only).
    law : Law, optional
        The control law; viscous with ``c_a = 0`` by default.
    machine : Machine, optional
        The absorber's machine, for ``mode`` ``"current"`` or ``"shunt"``.
    mode : {"ideal", "current", "shunt"}
        How the machine is represented (:mod:`emdamper.simulation.plant`).
    R_ext : float, optional
        Shunt resistance [ohm].
    label : str
        For tables and legends.

    Returns
    -------
    RideModel
        The closed loop (states: suspension deflection [m], body speed [m/s],
        tyre deflection [m], wheel speed [m/s], then the absorber's), one
        road input; a batch for families.

    Raises
    ------
    InputError
        For families that do not broadcast, or a bad element, law or mode.

    """
    law = law if law is not None else Law()
    if isinstance(element, Device):  # a preset: its parameters, and its name as the label
        label = label or element.name
        element = element.parameters
    plant = element_plant(element, machine, mode, R_ext)
    devices = element.shape if isinstance(element, Parameters) else ()
    try:
        shape = np.broadcast_shapes(devices, vehicle.shape)
    except ValueError:
        raise InputError(
            f"a device family of shape {devices} and a vehicle family of shape "
            f"{vehicle.shape} do not broadcast together"
        ) from None
    n = 4 + (plant.n_states if plant is not None else 0)
    corner = couple(element, law, pick(n, _VS), pick(n, _VU), 4, plant, mode)
    v_row = pick(n, _VS) - pick(n, _VU)
    A = np.zeros((*shape, n, n))
    if corner.rows is not None:
        A[..., 4:, :] = corner.rows
    force = corner.force
    q = vehicle
    # The vehicle's values as columns, so that a family broadcasts against the rows.
    m_s, m_u, k_s, k_t, c_s, c_tyre = (
        np.asarray(getattr(q, name))[..., None]
        for name in ("m_s", "m_u", "k_s", "k_t", "c_s", "c_tyre")
    )
    A[..., _SD, :] = v_row
    A[..., _VS, :] = (-k_s * pick(n, _SD) - c_s * v_row + force) / m_s
    A[..., _TD, _VU] = 1.0
    A[..., _VU, :] = (
        k_s * pick(n, _SD) + c_s * v_row - force - k_t * pick(n, _TD) - c_tyre * pick(n, _VU)
    ) / m_u
    # The road speed enters through the tyre: per design only if its damping
    # over the wheel's mass varies.
    tyre = np.asarray(q.c_tyre / q.m_u)
    B = np.zeros((*tyre.shape, n, 1))
    B[..., _TD, 0] = -1.0
    B[..., _VU, 0] = tyre
    zero = np.zeros(1)
    outputs = {
        "body_acceleration": (A[..., _VS, :].copy(), B[..., _VS, :].copy()),
        "suspension_deflection": (pick(n, _SD), zero),
        "tyre_deflection": (pick(n, _TD), zero),
        # More load on the road is positive: -(k_t (z_u - z_r) + c_tyre (dz_u - dz_r)).
        "dynamic_tyre_load": (-(k_t * pick(n, _TD) + c_tyre * pick(n, _VU)), c_tyre),
        "absorber_force": (force, zero),
        "actuator_force": (corner.actuator, zero),
    }
    forms = {"passive_damper": QuadraticForm.product(v_row, v_row, q.c_s), **corner.forms}
    weights = np.zeros((*shape, n))
    for index, value in zip((_SD, _VS, _TD, _VU), (q.k_s, q.m_s, q.k_t, q.m_u), strict=True):
        weights[..., index] = 0.5 * value
    one = shape == () and mode != "shunt"
    direction = pick(n, _VS) / q.m_s - pick(n, _VU) / q.m_u if one else None
    open_loop = None
    if corner.law is not None and direction is not None:
        open_loop = _open_quarter_car(q, corner, n, B, A, direction)
    commands = None
    if direction is not None:
        commands = build_commands([(corner, 4, direction, "")], outputs, {"body_acceleration": _VS})
    extra = plant.states if plant is not None else ()
    return RideModel(
        A=A,
        B=B,
        outputs=outputs,
        forms=forms,
        harvest_form=corner.harvest,
        electrical_forms=corner.electrical,
        vehicle=vehicle,
        label=label,
        static_loads={"dynamic_tyre_load": q.static_tyre_load},
        energy_weights=weights,
        open_loop=open_loop,
        state_names=(*STATES, *(f"absorber_{name}" for name in extra)),
        commands=commands,
    )


def _open_quarter_car(
    q: QuarterCar, corner: Corner, n: int, B: Array, closed: Array, direction: Array
) -> OpenLoop:
    """The quarter car with F_in and F_f as inputs (see :class:`OpenLoop`)."""
    limited = [LimitedCorner(corner, 4, direction, "")]

    def outputs(A: Array, Bo: Array) -> dict[str, tuple[Array, Array]]:
        zero = np.zeros(Bo.shape[1])
        load = np.zeros(Bo.shape[1])
        load[0] = q.c_tyre
        return {
            "body_acceleration": (A[_VS].copy(), Bo[_VS].copy()),
            "suspension_deflection": (pick(n, _SD), zero),
            "tyre_deflection": (pick(n, _TD), zero),
            "dynamic_tyre_load": (-(q.k_t * pick(n, _TD) + q.c_tyre * pick(n, _VU)), load),
        }

    return build_open_loop(closed, B, limited, outputs)
